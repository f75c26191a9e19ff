"""The render-time compositor and deep shadow maps."""

from __future__ import annotations

import ctypes
from typing import Any, Optional, Sequence, Tuple

import numpy as np

from ._capi import DeepcutReduction, check, lib
from .images import Flat, Image, _Handle, _Windowed, Options, Reduction, _handle, _handles, _options, _out


class Compositor(_Handle):
    """``DeepcutCompositor``: a renderer's fragments in, exact cutouts out.

    ``width`` × ``height`` pixels of ``subpixels``² subpixels each, with the named
    premultiplied ``colours``. With ``unsorted`` the fragments of a subpixel may come in any
    order (they are sorted at the end); with ``record`` every fragment is kept, for
    :meth:`finish_deep` and :meth:`shadow_map`. Not for concurrent use from several threads.
    """

    _free_name = "deepcut_compositor_free"
    _kind = "compositor"

    def __init__(
        self,
        width: int,
        height: int,
        subpixels: int = 1,
        colours: Sequence[str] = ("R", "G", "B"),
        unsorted: bool = False,
        record: bool = False,
    ) -> None:
        self._ptr = None
        if isinstance(colours, str):
            raise TypeError("colours must be a sequence of channel names")
        self._colour_count = len(colours)
        names = [c.encode("utf-8") for c in colours]
        cnames = (ctypes.c_char_p * max(1, len(names)))(*names)
        out = _out()
        check(
            lib.deepcut_compositor_new(
                width, height, subpixels, cnames, len(names), int(bool(unsorted)), int(bool(record)), ctypes.byref(out)
            )
        )
        _Handle.__init__(self, out.value or 0)

    def add(
        self,
        x: int,
        y: int,
        z: float,
        colour: Sequence[float],
        alpha: Any,
        sx: int = 0,
        sy: int = 0,
        cutout: bool = False,
    ) -> None:
        """Adds a fragment at subpixel (``sx``, ``sy``) of pixel (``x``, ``y``) at depth ``z``:
        premultiplied ``colour`` (one value per colour channel), ``alpha`` (one value, or three
        for R, G, B), and ``cutout`` for a fragment that only holds out."""
        c = np.ascontiguousarray(colour, dtype=np.float32).reshape(-1)
        a = np.ascontiguousarray(np.atleast_1d(alpha), dtype=np.float32).reshape(-1)
        fp = ctypes.POINTER(ctypes.c_float)
        check(
            lib.deepcut_compositor_add(
                self._live,
                x,
                y,
                sx,
                sy,
                float(z),
                c.ctypes.data_as(fp),
                c.size,
                a.ctypes.data_as(fp),
                a.size,
                int(bool(cutout)),
            )
        )

    def finish(self) -> Flat:
        """The flat result (colours, ``A``, ``AR``, ``AG``, ``AB``), box filtered to pixels; the
        compositor stays usable."""
        out = _out()
        check(lib.deepcut_compositor_finish(self._live, ctypes.byref(out)))
        return Flat._wrap(out.value)

    def finish_deep(self) -> Tuple[Image, Image]:
        """The recorded fragments as deep ``(elements, holdouts)`` at subpixel resolution, so
        the cutout can be redone with :func:`deepcut.cutout` (needs ``record``)."""
        elements, holdouts = _out(), _out()
        check(lib.deepcut_compositor_finish_deep(self._live, ctypes.byref(elements), ctypes.byref(holdouts)))
        return Image._wrap(elements.value), Image._wrap(holdouts.value)

    def finish_deep_masked(self) -> Tuple[Image, Image]:
        """The recorded fragments as deep ``(elements, holdouts)`` at pixel resolution with
        OpenDCX subpixel masks (``deepabuf.sp1``, ``deepabuf.sp2``): each fragment a sample
        covering its subpixel. :func:`deepcut.cutout` composites them per subpixel into
        :meth:`finish`'s pixels (needs ``record`` and subpixels per side dividing 8)."""
        elements, holdouts = _out(), _out()
        check(lib.deepcut_compositor_finish_deep_masked(self._live, ctypes.byref(elements), ctypes.byref(holdouts)))
        return Image._wrap(elements.value), Image._wrap(holdouts.value)

    def shadow_map(self, options: Optional[Options] = None, **opts: Any) -> "ShadowMap":
        """The shadow map of every recorded fragment (needs ``record``)."""
        c = _options(options, opts)
        out = _out()
        check(lib.deepcut_shadow_from_compositor(self._live, ctypes.byref(c), ctypes.byref(out)))
        return ShadowMap._wrap(out.value)



class ShadowMap(_Windowed):
    """``DeepcutShadowMap``: what a light sees, for transmittance lookups."""

    _free_name = "deepcut_shadow_free"
    _window_name = "deepcut_shadow_window"
    _kind = "shadow map"

    @classmethod
    def from_image(cls, image: Image, options: Optional[Options] = None, **opts: Any) -> "ShadowMap":
        """The map of a deep image: its visibility, tidied; colour is dropped. The options'
        model is the one lookups use."""
        c = _options(options, opts)
        out = _out()
        check(lib.deepcut_shadow_from_image(_handle(image, Image, "image"), ctypes.byref(c), ctypes.byref(out)))
        return cls._wrap(out.value)

    @classmethod
    def from_visibility(cls, image: Image, options: Optional[Options] = None, **opts: Any) -> "ShadowMap":
        """A map from an image that already holds visibility (a map written and read back),
        taken as it is; pass the model it was made with."""
        c = _options(options, opts)
        out = _out()
        check(lib.deepcut_shadow_from_visibility(_handle(image, Image, "image"), ctypes.byref(c), ctypes.byref(out)))
        return cls._wrap(out.value)

    def transmittance(self, x: int, y: int, z: float) -> Tuple[float, float, float]:
        """R, G, B transmittance at depth ``z`` through pixel (``x``, ``y``): 1 outside the
        window; points at ``z`` count."""
        rgb = (ctypes.c_double * 3)()
        check(lib.deepcut_shadow_transmittance(self._live, x, y, float(z), rgb))
        return (rgb[0], rgb[1], rgb[2])

    def filtered(self, u: float, v: float, z: float) -> Tuple[float, float, float]:
        """Bilinear (percentage-closer) lookup at continuous (``u``, ``v``), pixel (x, y)
        covering [x, x+1) × [y, y+1)."""
        rgb = (ctypes.c_double * 3)()
        check(lib.deepcut_shadow_filtered(self._live, float(u), float(v), float(z), rgb))
        return (rgb[0], rgb[1], rgb[2])

    def lookup(self, x: Any, y: Any, z: Any) -> np.ndarray:
        """Many lookups at once, in parallel: an (n, 3) float64 array of R, G, B."""
        xs = np.ascontiguousarray(x, dtype=np.int32).reshape(-1)
        ys = np.ascontiguousarray(y, dtype=np.int32).reshape(-1)
        zs = np.ascontiguousarray(z, dtype=np.float32).reshape(-1)
        if not (xs.size == ys.size == zs.size):
            raise ValueError(f"x, y and z hold {xs.size}, {ys.size} and {zs.size} values")
        out = np.empty((xs.size, 3), dtype=np.float64)
        if xs.size:
            check(lib.deepcut_shadow_lookup_many(self._live, xs.ctypes.data, ys.ctypes.data, zs.ctypes.data, xs.size, out.ctypes.data))
        return out

    def compress(self, tolerance: float) -> Tuple["ShadowMap", Reduction]:
        """A map with fewer samples, its transmittance within ``tolerance`` of this one's at
        every depth (read with the linear model)."""
        out = _out()
        report = DeepcutReduction()
        check(lib.deepcut_shadow_compress(self._live, float(tolerance), ctypes.byref(out), ctypes.byref(report)))
        return ShadowMap._wrap(out.value), Reduction._from_c(report)

    def image(self) -> Image:
        """A copy of the map's visibility as a deep image, to write."""
        out = _out()
        check(lib.deepcut_shadow_image(self._live, ctypes.byref(out)))
        return Image._wrap(out.value)



def shadow_map(image: Image, options: Optional[Options] = None, **opts: Any) -> ShadowMap:
    """The shadow map of a deep image (see :meth:`ShadowMap.from_image`)."""
    return ShadowMap.from_image(image, options, **opts)


def merge_shadow_maps(maps: Sequence[ShadowMap], options: Optional[Options] = None, **opts: Any) -> ShadowMap:
    """Merges one or more maps: transmittances multiply at every depth."""
    c = _options(options, opts)
    hs = _handles(maps, ShadowMap, "maps")
    out = _out()
    check(lib.deepcut_shadow_merge(hs, len(hs), ctypes.byref(c), ctypes.byref(out)))
    return ShadowMap._wrap(out.value)
