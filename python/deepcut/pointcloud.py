"""Deep samples as points in world space, through a camera as OpenEXR records one
(``worldToCamera``, ``worldToNDC``), and written as binary PLY."""

from __future__ import annotations

import ctypes
import os
from dataclasses import dataclass
from typing import List, Union

import numpy as np

from . import _capi
from ._capi import DeepcutCamera, check, lib
from .images import Image, PathLike, Window, _Handle, _handle, _out, _part_selector, _window


@dataclass
class Camera:
    """A camera: ``world_to_camera`` and ``world_to_ndc`` as 4 x 4 arrays acting on row vectors
    (Imath's ``M44f``: translation in the last row); camera space left-handed, +z forward; NDC
    (0, 0) the upper left corner of ``display`` (the display window), (1, 1) its lower right."""

    world_to_camera: np.ndarray
    world_to_ndc: np.ndarray
    display: Window

    def _to_c(self) -> DeepcutCamera:
        c = DeepcutCamera()
        for name in ("world_to_camera", "world_to_ndc"):
            m = np.asarray(getattr(self, name), dtype=np.float64)
            if m.shape != (4, 4):
                raise ValueError(f"{name} must be a 4 x 4 matrix, not of shape {m.shape}")
            setattr(c, name, (ctypes.c_double * 16)(*m.ravel()))
        c.display = _capi.DeepcutWindow(*(int(v) for v in self.display))
        return c

    @classmethod
    def _from_c(cls, c: DeepcutCamera) -> "Camera":
        def m(a) -> np.ndarray:
            return np.array(list(a), dtype=np.float64).reshape(4, 4)

        return cls(m(c.world_to_camera), m(c.world_to_ndc), _window(c.display))


def read_camera(path: PathLike, part: Union[None, int, str] = None) -> Camera:
    """The camera a deep part's header records (``worldToCamera``, ``worldToNDC``) and its
    display window; a header without them raises :class:`deepcut.Error` naming them."""
    name, index = _part_selector(part)
    c = DeepcutCamera()
    check(lib.deepcut_camera_read(os.fsencode(path), name, index, ctypes.byref(c)))
    return Camera._from_c(c)


class Points(_Handle):
    """Points held by deepcut (``DeepcutPoints``): a deep image's samples in world space."""

    _free_name = "deepcut_points_free"
    _kind = "set of points"

    def __len__(self) -> int:
        n = ctypes.c_size_t()
        check(lib.deepcut_points_count(self._live, ctypes.byref(n)))
        return n.value

    def _read(self, which: int) -> np.ndarray:
        n = len(self)
        out = np.empty((n, 3) if which < 2 else n, dtype=np.float32)
        if n:
            args = [None, None, None]
            args[which] = out.ctypes.data
            check(lib.deepcut_points_read(self._live, *args))
        return out

    @property
    def positions(self) -> np.ndarray:
        """(n, 3) float32: x, y, z of every point."""
        return self._read(0)

    @property
    def colours(self) -> np.ndarray:
        """(n, 3) float32: R, G, B unpremultiplied by each point's alpha."""
        return self._read(1)

    @property
    def alphas(self) -> np.ndarray:
        """(n,) float32."""
        return self._read(2)

    @property
    def id_names(self) -> List[str]:
        n = ctypes.c_size_t()
        check(lib.deepcut_points_id_count(self._live, ctypes.byref(n)))
        names = []
        for i in range(n.value):
            name = ctypes.c_char_p()
            check(lib.deepcut_points_id_name(self._live, i, ctypes.byref(name)))
            names.append((name.value or b"").decode("utf-8"))
        return names

    def ids(self, name: str) -> np.ndarray:
        """(n,) uint32: the ids of channel ``name``."""
        out = np.empty(len(self), dtype=np.uint32)
        check(lib.deepcut_points_read_ids(self._live, name.encode("utf-8"), out.ctypes.data if out.size else None))
        return out

    def write_ply(self, path: PathLike) -> None:
        """Writes the points as binary little-endian PLY (position, colour, alpha, 8-bit sRGB
        colour, ids), whole or not at all."""
        check(lib.deepcut_points_write_ply(self._live, os.fsencode(path)))

    def __repr__(self) -> str:
        if self._ptr is None:
            return "<deepcut.Points (freed)>"
        return f"<deepcut.Points {len(self)} points, ids {self.id_names}>"


def points(image: Image, camera: Camera) -> Points:
    """The samples of ``image`` as points in the world ``camera`` sees: the point of
    camera-space depth ``Z`` through its pixel's centre (a volume's front), in sample order;
    samples at an infinite depth are left out."""
    if not isinstance(camera, Camera):
        raise TypeError(f"camera must be a deepcut.Camera, not {type(camera).__name__}")
    c = camera._to_c()
    out = _out()
    check(lib.deepcut_points(_handle(image, Image, "image"), ctypes.byref(c), ctypes.byref(out)))
    return Points._wrap(out.value)


__all__ = ["Camera", "Points", "points", "read_camera"]
