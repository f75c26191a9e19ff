"""Deep images to and from OpenImageIO's Python module, when it is installed.

OpenImageIO's Python ``DeepData`` gives its values one at a time (``deep_value``), so these
conversions copy sample by sample: convenient for tools and tests, not the way to move large
images (read files with :func:`deepcut.read` instead).
"""

from __future__ import annotations

from typing import Any, Dict, List, Union

import numpy as np

from .images import Image, Window

try:
    import OpenImageIO as _oiio  # type: ignore[import-not-found]
except ImportError:  # pragma: no cover - depends on the machine
    _oiio = None


def available() -> bool:
    """Whether OpenImageIO's Python module can be imported."""
    return _oiio is not None


def _require() -> Any:
    if _oiio is None:
        raise ImportError("OpenImageIO's Python module is not installed (Debian: python3-openimageio)")
    return _oiio


def _dtype(typedesc: Any) -> np.dtype:
    text = str(typedesc)
    if text == "half":
        return np.dtype(np.float16)
    if text == "uint":
        return np.dtype(np.uint32)
    if text == "float":
        return np.dtype(np.float32)
    raise TypeError(f"deepcut cannot hold an OpenImageIO deep channel of type {text}")


def image_from_deepdata(deepdata: Any, window: Window, value_policy: Union[str, int] = "reject") -> Image:
    """A deepcut image from an OpenImageIO ``DeepData`` over ``window`` (x_min, y_min, x_max,
    y_max), whose pixels are in row-major order; each channel keeps its type."""
    _require()
    x0, y0, x1, y1 = window
    width, height = x1 - x0 + 1, y1 - y0 + 1
    if width * height != deepdata.pixels:
        raise ValueError(f"window {window} has {width * height} pixels but the DeepData has {deepdata.pixels}")
    counts = np.array([deepdata.samples(p) for p in range(deepdata.pixels)], dtype=np.uint32)
    channels: Dict[str, np.ndarray] = {}
    for c in range(deepdata.channels):
        dtype = _dtype(deepdata.channeltype(c))
        get = deepdata.deep_value_uint if dtype == np.uint32 else deepdata.deep_value
        values: List[float] = [get(p, c, s) for p in range(deepdata.pixels) for s in range(int(counts[p]))]
        channels[deepdata.channelname(c)] = np.array(values, dtype=dtype)
    return Image(counts.reshape(height, width), channels, window=window, value_policy=value_policy)


def image_from_imagebuf(buf: Any, value_policy: Union[str, int] = "reject") -> Image:
    """A deepcut image from a deep OpenImageIO ``ImageBuf`` (its data window)."""
    _require()
    if not buf.deep:
        raise ValueError("the ImageBuf is not deep")
    spec = buf.spec()
    window = (spec.x, spec.y, spec.x + spec.width - 1, spec.y + spec.height - 1)
    return image_from_deepdata(buf.deepdata(), window, value_policy=value_policy)


def imagebuf_from_image(image: Image) -> Any:
    """A deep OpenImageIO ``ImageBuf`` holding ``image`` (channels as stored: float, half, uint)."""
    oiio = _require()
    types = image.channel_types
    names = list(types)
    x0, y0, x1, y1 = image.window
    height, width = image.shape
    spec = oiio.ImageSpec(width, height, len(names), oiio.FLOAT)
    spec.x, spec.y = x0, y0
    spec.channelnames = tuple(names)
    formats = {np.dtype(np.float32): oiio.FLOAT, np.dtype(np.float16): oiio.HALF, np.dtype(np.uint32): oiio.UINT}
    spec.channelformats = tuple(formats[types[n]] for n in names)
    for role, name in (("z_channel", "Z"), ("alpha_channel", "A")):
        if name in names:
            setattr(spec, role, names.index(name))
    spec.deep = True
    buf = oiio.ImageBuf(spec)
    counts = image.sample_counts()
    values = [image.channel(n) for n in names]
    offset = 0
    for y in range(height):
        for x in range(width):
            n = int(counts[y, x])
            buf.set_deep_samples(x0 + x, y0 + y, 0, n)
            for c, column in enumerate(values):
                setter = buf.set_deep_value_uint if column.dtype == np.uint32 else buf.set_deep_value
                for s in range(n):
                    v = column[offset + s]
                    setter(x0 + x, y0 + y, 0, c, s, int(v) if column.dtype == np.uint32 else float(v))
            offset += n
    return buf


def deepdata_from_image(image: Image) -> Any:
    """An OpenImageIO ``DeepData`` holding ``image``."""
    return imagebuf_from_image(image).deepdata()
