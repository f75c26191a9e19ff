"""Flat composites written straight into the caller's NumPy array (``deepcut_flatten_into``
and friends): no :class:`deepcut.Flat` is made and nothing is copied, and with
``keep_empty=True`` only the pixels where some input has a sample are touched, so a sparse
frame written into a reused array costs what its samples cost.

The array is ``(height, width, channels)`` (or ``(height, width)``, one channel), float32 or
float16, any strides (a view of a larger array, flipped, transposed): deepcut writes at its
strides. Its ``window`` is the data window it covers; pixels outside the inputs are empty
(0, ``Z`` +inf). float32 values are the :func:`deepcut.flatten` result bit for bit, float16
values that result rounded to nearest even (as ``astype(np.float16)``)."""

from __future__ import annotations

import ctypes
from typing import Any, List, Optional, Sequence, Union

import numpy as np

from . import _capi
from ._capi import DeepcutFlatTarget, check, lib
from .images import (
    _TYPE_FLOAT,
    _TYPE_HALF,
    Flat,
    Image,
    Options,
    Window,
    _handle,
    _handles,
    _options,
    _out,
    _parts,
)

__all__ = ["composite_channels", "composite_into", "cutout_into", "flatten_into", "merge_flat_into"]

_TYPES = {np.dtype(np.float32): _TYPE_FLOAT, np.dtype(np.float16): _TYPE_HALF}


def composite_channels(images: Sequence[Image], parts: Optional[Sequence[Union[str, int]]] = None) -> List[str]:
    """The channels a flat composite of ``images`` (``parts`` as :func:`deepcut.composite`)
    has, in its order, without compositing: the default channels of the ``*_into`` calls."""
    hs = _handles(images, Image, "images")
    ps = _parts(len(hs), parts)
    out = _out()
    check(lib.deepcut_composite_channels(hs, ps, len(hs), ctypes.byref(out)))
    with Flat._wrap(out.value) as names:
        return names.channel_names


def _origin(images: Sequence[Image]) -> tuple:
    """The top-left corner of the union of the images' windows."""
    windows = [i.window for i in images]
    return min(w[0] for w in windows), min(w[1] for w in windows)


def _into(
    call: Any,
    inputs: Sequence[Image],
    parts: Optional[Sequence[Union[str, int]]],
    out: np.ndarray,
    channels: Optional[Sequence[str]],
    window: Optional[Window],
    keep_empty: bool,
    options: Optional[Options],
    opts: Any,
) -> np.ndarray:
    """Describes ``out`` to deepcut and runs ``call(options, target)``."""
    if not isinstance(out, np.ndarray):
        raise TypeError(f"out must be a NumPy array, not {type(out).__name__}")
    if out.dtype not in _TYPES or not out.dtype.isnative:
        raise TypeError(f"out has dtype {out.dtype}: deepcut writes float32 or float16 (native byte order)")
    if out.ndim not in (2, 3):
        raise ValueError(f"out must be (height, width, channels) or (height, width), not {out.ndim}-D")
    if not out.flags.writeable:
        raise ValueError("out is read-only")
    if not out.flags.aligned:
        raise ValueError("out is not aligned to its values")
    height, width = out.shape[:2]
    count = out.shape[2] if out.ndim == 3 else 1
    if channels is None:
        channels = composite_channels(inputs, parts)
    elif isinstance(channels, str):
        channels = [channels]
    channels = list(channels)
    if len(channels) != count:
        raise ValueError(f"out holds {count} channels but {len(channels)} are named ({', '.join(channels)})")
    if window is None:
        x0, y0 = _origin(inputs) if inputs else (0, 0)
        window = (x0, y0, x0 + width - 1, y0 + height - 1)
    if len(window) != 4:
        raise ValueError("window must be (x_min, y_min, x_max, y_max)")
    x0, y0, x1, y1 = (int(v) for v in window)
    if (max(x1 - x0 + 1, 0), max(y1 - y0 + 1, 0)) != (width, height):
        raise ValueError(f"window {tuple(window)} is {x1 - x0 + 1}x{y1 - y0 + 1} pixels but out is {width}x{height}")
    names = [n.encode("utf-8") for n in channels]
    c_names = (ctypes.c_char_p * max(1, len(names)))(*names)
    channel_stride = out.strides[2] if out.ndim == 3 else 0
    c_offsets = (ctypes.c_ssize_t * max(1, count))(*(k * channel_stride for k in range(count)))
    t = DeepcutFlatTarget()
    t.window = _capi.DeepcutWindow(x0, y0, x1, y1)
    t.data = out.ctypes.data if out.size else None
    t.sample_type = _TYPES[out.dtype]
    # A stride along an axis of one element is never taken: any step past the others will do.
    t.x_stride = out.strides[1] if width > 1 else out.itemsize * (abs(channel_stride) * count + 1)
    t.y_stride = out.strides[0] if height > 1 else abs(t.x_stride) * (width + 1)
    t.channel_names = c_names
    t.channel_offsets = c_offsets
    t.channel_count = len(names)
    t.keep_empty = 1 if keep_empty else 0
    c = _options(options, opts)
    check(call(ctypes.byref(c), ctypes.byref(t)))
    return out


def flatten_into(
    image: Image,
    out: np.ndarray,
    channels: Optional[Sequence[str]] = None,
    window: Optional[Window] = None,
    keep_empty: bool = False,
    options: Optional[Options] = None,
    **opts: Any,
) -> np.ndarray:
    """Flattens ``image`` into ``out`` and returns it: channel ``k`` of ``out`` is the flat
    channel ``channels[k]`` (default: the flatten's channels in order; a name the result lacks
    is written 0). ``window`` is the data window ``out`` covers (default: ``out``'s size from
    the image's top-left corner, where :func:`deepcut.flatten`'s arrays start). With
    ``keep_empty``, pixels without samples are left as ``out`` had them."""
    h = _handle(image, Image, "image")
    return _into(
        lambda o, t: lib.deepcut_flatten_into(h, o, t), [image], None, out, channels, window, keep_empty, options, opts
    )


def merge_flat_into(
    images: Sequence[Image],
    out: np.ndarray,
    channels: Optional[Sequence[str]] = None,
    window: Optional[Window] = None,
    keep_empty: bool = False,
    options: Optional[Options] = None,
    **opts: Any,
) -> np.ndarray:
    """:func:`deepcut.merge_flat` into ``out`` (see :func:`flatten_into`)."""
    hs = _handles(images, Image, "images")
    return _into(
        lambda o, t: lib.deepcut_merge_flat_into(hs, len(hs), o, t),
        list(images),
        None,
        out,
        channels,
        window,
        keep_empty,
        options,
        opts,
    )


def cutout_into(
    image: Image,
    holdouts: Sequence[Image],
    out: np.ndarray,
    channels: Optional[Sequence[str]] = None,
    window: Optional[Window] = None,
    keep_empty: bool = False,
    options: Optional[Options] = None,
    **opts: Any,
) -> np.ndarray:
    """:func:`deepcut.cutout` into ``out`` (see :func:`flatten_into`); the default window
    starts at the corner of every input's windows."""
    h = _handle(image, Image, "image")
    hs = _handles(holdouts, Image, "holdouts")
    inputs = [image, *holdouts]
    parts = ["element"] + ["holdout"] * len(hs)
    return _into(
        lambda o, t: lib.deepcut_cutout_into(h, hs, len(hs), o, t),
        inputs,
        parts,
        out,
        channels,
        window,
        keep_empty,
        options,
        opts,
    )


def composite_into(
    images: Sequence[Image],
    out: np.ndarray,
    parts: Optional[Sequence[Union[str, int]]] = None,
    channels: Optional[Sequence[str]] = None,
    window: Optional[Window] = None,
    keep_empty: bool = False,
    options: Optional[Options] = None,
    **opts: Any,
) -> np.ndarray:
    """:func:`deepcut.composite` into ``out`` (see :func:`flatten_into`)."""
    hs = _handles(images, Image, "images")
    ps = _parts(len(hs), parts)
    return _into(
        lambda o, t: lib.deepcut_composite_into(hs, ps, len(hs), o, t),
        list(images),
        parts,
        out,
        channels,
        window,
        keep_empty,
        options,
        opts,
    )
