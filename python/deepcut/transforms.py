"""Deep images remade sample by sample: flat images made deep, moves across the frame and in
depth, grades by depth, and two images mixed by a flat mask."""

from __future__ import annotations

import ctypes
import math
from typing import Any, Optional, Sequence, Union

from ._capi import DeepcutDeepen, DeepcutGrade, check, lib
from .images import FILTERS, MODELS, Flat, Image, Options, _enum, _handle, _options, _out

# DeepcutDepthFrom: where a deepened pixel's sample lies.
DEPTH_FROM = {"channels": 0, "constant": 1}

Colour = Union[float, Sequence[float]]


def _deepen_settings(
    z: Optional[float] = None, thickness: float = 0.0, model: Union[str, int] = "exponential", keep_empty: bool = False
) -> DeepcutDeepen:
    """``DeepcutDeepen`` from the keyword arguments of :func:`deepen`."""
    d = DeepcutDeepen()
    check(lib.deepcut_deepen_default(ctypes.byref(d)))
    if z is not None:
        d.depth_from = DEPTH_FROM["constant"]
        d.depth = float(z)
    d.thickness = float(thickness)
    d.model = _enum(model, MODELS, "model")
    d.keep_empty = int(bool(keep_empty))
    return d


def deepen(
    flat: Flat, z: Optional[float] = None, thickness: float = 0.0, model: Union[str, int] = "exponential", keep_empty: bool = False
) -> Image:
    """``flat`` as a deep image, one sample per pixel that holds anything: at its ``Z`` (and
    ``ZBack``, when it has one and no ``thickness``) or at ``z`` for every pixel; a point, or a
    volume ``thickness`` deep read under ``model`` (recorded on the result); pixels of alpha and
    colour 0 get none unless ``keep_empty``. Every other channel keeps its name and value. A
    point image flattens back to ``flat`` bit for bit."""
    how = _deepen_settings(z, thickness, model, keep_empty)
    out = _out()
    check(lib.deepcut_deepen(_handle(flat, Flat, "flat"), ctypes.byref(how), ctypes.byref(out)))
    return Image._wrap(out.value)


def _whole(v: float) -> bool:
    return math.isfinite(v) and float(v).is_integer() and abs(v) < 2**31


def translate(
    image: Image, dx: float, dy: float, filter: str = "triangle", options: Optional[Options] = None, **opts: Any
) -> Image:
    """``image`` moved by (``dx``, ``dy``) pixels: by whole pixels every sample as it was and the
    window moved; by a fraction, resampled with ``filter`` (``"box"``, ``"triangle"`` or
    ``"gaussian"``), so its flatten is the same move of the flatten, to float rounding."""
    out = _out()
    h = _handle(image, Image, "image")
    if _whole(dx) and _whole(dy):
        check(lib.deepcut_translate(h, int(dx), int(dy), ctypes.byref(out)))
    else:
        c = _options(options, opts)
        f = _enum(filter, FILTERS, "filter")
        check(lib.deepcut_translate_filtered(h, float(dx), float(dy), f, ctypes.byref(c), ctypes.byref(out)))
    return Image._wrap(out.value)


def depth_transform(image: Image, scale: float = 1.0, offset: float = 0.0) -> Image:
    """``image`` with every depth ``z`` (and ``ZBack``) made ``z * scale + offset``; ``scale``
    must be above 0. Alphas and colours as they were: the flatten changes in depth only."""
    out = _out()
    check(lib.deepcut_depth_transform(_handle(image, Image, "image"), float(scale), float(offset), ctypes.byref(out)))
    return Image._wrap(out.value)


def _rgb(value: Colour, what: str) -> "ctypes.Array[ctypes.c_float]":
    if isinstance(value, (int, float)):
        values = [float(value)] * 3
    else:
        values = [float(v) for v in value]
        if len(values) != 3:
            raise ValueError(f"{what} must be one number or three (R, G, B), not {len(values)}")
    return (ctypes.c_float * 3)(*values)


def _grade_settings(
    gain: Colour = 1.0,
    offset: Colour = 0.0,
    gamma: Colour = 1.0,
    saturation: float = 1.0,
    near: float = -math.inf,
    far: float = math.inf,
    near_ramp: float = 0.0,
    far_ramp: float = 0.0,
    mix: float = 1.0,
) -> DeepcutGrade:
    """``DeepcutGrade`` from the keyword arguments of :func:`grade`."""
    g = DeepcutGrade()
    check(lib.deepcut_grade_default(ctypes.byref(g)))
    g.gain, g.offset, g.gamma = _rgb(gain, "gain"), _rgb(offset, "offset"), _rgb(gamma, "gamma")
    g.saturation, g.near, g.far = float(saturation), float(near), float(far)
    g.near_ramp, g.far_ramp, g.mix = float(near_ramp), float(far_ramp), float(mix)
    return g


def grade(
    image: Image,
    gain: Colour = 1.0,
    offset: Colour = 0.0,
    gamma: Colour = 1.0,
    saturation: float = 1.0,
    near: float = -math.inf,
    far: float = math.inf,
    near_ramp: float = 0.0,
    far_ramp: float = 0.0,
    mix: float = 1.0,
    mask: Optional[Flat] = None,
    mask_channel: str = "A",
    options: Optional[Options] = None,
    **opts: Any,
) -> Image:
    """``image`` graded by depth: per sample, ``saturation`` (around Rec. 709 luma), ``gain``,
    ``offset`` and ``gamma`` (each one number or R, G, B) on the colour unpremultiplied by its
    alpha, premultiplied back, alpha untouched; in full over ``[near, far)``, rising over
    ``near_ramp`` in front and falling over ``far_ramp`` behind (volumes across an edge cut
    there); weighted by channel ``mask_channel`` of ``mask`` (values 0 to 1, its window holding
    the image's) and ``mix``. A grade that changes nothing, and a mask of 0, change no bit."""
    g = _grade_settings(gain, offset, gamma, saturation, near, far, near_ramp, far_ramp, mix)
    c = _options(options, opts)
    m = None if mask is None else _handle(mask, Flat, "mask")
    out = _out()
    check(
        lib.deepcut_grade(
            _handle(image, Image, "image"), ctypes.byref(g), m, mask_channel.encode("utf-8"), ctypes.byref(c), ctypes.byref(out)
        )
    )
    return Image._wrap(out.value)


def keymix(a: Image, b: Image, mask: Flat, mask_channel: str = "A") -> Image:
    """``a`` where channel ``mask_channel`` of ``mask`` is 1, ``b`` where it is 0; in between
    both pixels' samples, A's alphas and colours weighted by the mask, B's by 1 minus it.
    Samples are copied bit for bit where the mask is 0 or 1. The images need the same
    channels; the result spans the union of their windows, which the mask's must hold."""
    out = _out()
    check(
        lib.deepcut_keymix(
            _handle(a, Image, "a"),
            _handle(b, Image, "b"),
            _handle(mask, Flat, "mask"),
            mask_channel.encode("utf-8"),
            ctypes.byref(out),
        )
    )
    return Image._wrap(out.value)


__all__ = ["DEPTH_FROM", "deepen", "depth_transform", "grade", "keymix", "translate"]
