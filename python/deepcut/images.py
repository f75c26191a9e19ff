"""Deep and flat images, options, and the compositing operations."""

from __future__ import annotations

import ctypes
import os
from dataclasses import dataclass, fields
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _capi
from ._capi import DeepcutChannel, DeepcutImageDesc, DeepcutOptions, DeepcutReduction, DeepcutReport, check, lib

Window = Tuple[int, int, int, int]
"""A data window ``(x_min, y_min, x_max, y_max)``, inclusive, as OpenEXR's."""

PathLike = Union[str, "os.PathLike[str]"]

MODELS = {"exponential": 0, "linear": 1}
# DEEPCUT_MODEL_NONE: an image that records no model.
_NO_MODEL = 2
COINCIDENCES = {"symmetric": 0, "midpoint": 1, "log": 2, "ordered": 3}
DEPTHS = {"front": 0, "opaque": 1, "weighted": 2}
VALUE_POLICIES = {"reject": 0, "sanitise": 1}
COMPRESSIONS = {"none": 0, "rle": 1, "zips": 2}
PARTS = {"element": 0, "holdout": 1}
SUBPIXEL = {"on": 0, "off": 1}

# OpenDCX's per-sample subpixel masks and flags: UINT channels of an image (FLOAT in files).
MASK_CHANNELS = ("deepabuf.sp1", "deepabuf.sp2")
"""The mask's bits 0-31 and 32-63; bit ``sy * 8 + sx``, ``sy`` counted from the pixel's bottom."""
FLAGS_CHANNEL = "deepmeta.flags"
"""The flags: the bits of :data:`SAMPLE_FLAGS`, and a partial-coverage count out of 256."""
SAMPLE_FLAGS = {"linear": 0x1, "matte": 0x2, "additive": 0x4, "partial-coverage": 0xFF00}

_TYPE_UINT, _TYPE_HALF, _TYPE_FLOAT = 0, 1, 2
_DTYPES = {_TYPE_UINT: np.dtype(np.uint32), _TYPE_HALF: np.dtype(np.float16), _TYPE_FLOAT: np.dtype(np.float32)}
_SAMPLE_TYPES = {np.dtype(np.uint32): _TYPE_UINT, np.dtype(np.float16): _TYPE_HALF, np.dtype(np.float32): _TYPE_FLOAT}
_LAYOUT_CONTIGUOUS = 0


def _enum(value: Union[str, int], table: Mapping[str, int], what: str) -> int:
    """A C enum value from its lower-case name (``"linear"``) or the integer itself."""
    if isinstance(value, str):
        try:
            return table[value.lower()]
        except KeyError:
            raise ValueError(f"unknown {what} {value!r}: expected one of {', '.join(table)}") from None
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool):
        return int(value)
    raise TypeError(f"{what} must be a name ({', '.join(table)}) or an integer, not {type(value).__name__}")


@dataclass
class Options:
    """``DeepcutOptions``, field for field, with the C names.

    ``model``: ``"exponential"`` (default, as OpenEXR) or ``"linear"`` (the seed paper);
    ``coincidence``: ``"symmetric"`` (default), ``"midpoint"``, ``"log"`` or ``"ordered"``;
    ``depth``: ``"front"`` (default), ``"opaque"`` or ``"weighted"``; ``threads``: worker
    threads, 0 for every core (results do not depend on it); ``tolerance``: the largest error
    allowed inside a stored volume sample of a deep output (default 1e-4); ``subpixel``:
    composite samples with OpenDCX subpixel masks or flags per subpixel (default ``True``;
    ``False`` takes every sample to cover its pixel); ``subpixel_filter``: how subpixels are
    weighted into their pixel, a resize filter's name (default ``"box"``, their mean). Names
    or the C integer values are accepted.
    """

    model: Union[str, int] = "exponential"
    coincidence: Union[str, int] = "symmetric"
    depth: Union[str, int] = "front"
    threads: int = 0
    tolerance: Optional[float] = None
    subpixel: Union[bool, str, int] = True
    subpixel_filter: Union[str, int] = "box"

    def to_c(self) -> DeepcutOptions:
        out = DeepcutOptions()
        check(lib.deepcut_options_default(ctypes.byref(out)))
        out.model = _enum(self.model, MODELS, "model")
        out.coincidence = _enum(self.coincidence, COINCIDENCES, "coincidence policy")
        out.depth = _enum(self.depth, DEPTHS, "depth")
        if isinstance(self.threads, bool) or not isinstance(self.threads, (int, np.integer)) or self.threads < 0:
            raise ValueError(f"threads must be an integer >= 0, not {self.threads!r}")
        out.threads = int(self.threads)
        if self.tolerance is not None:
            out.tolerance = float(self.tolerance)
        if isinstance(self.subpixel, bool):
            out.subpixel = SUBPIXEL["on" if self.subpixel else "off"]
        else:
            out.subpixel = _enum(self.subpixel, SUBPIXEL, "subpixel mode")
        out.subpixel_filter = _enum(self.subpixel_filter, FILTERS, "filter")
        return out


_OPTION_NAMES = {f.name for f in fields(Options)}


def _options(options: Optional[Options], overrides: Mapping[str, Any]) -> DeepcutOptions:
    """The C options: ``options`` (or the defaults) with keyword ``overrides`` applied."""
    unknown = set(overrides) - _OPTION_NAMES
    if unknown:
        raise TypeError(f"unknown option {', '.join(sorted(unknown))}: expected {', '.join(sorted(_OPTION_NAMES))}")
    if options is not None and not isinstance(options, Options):
        raise TypeError(f"options must be a deepcut.Options, not {type(options).__name__}")
    base = options or Options()
    values = {f.name: getattr(base, f.name) for f in fields(Options)}
    values.update(overrides)
    return Options(**values).to_c()


@dataclass(frozen=True)
class Report:
    """Repairs made under ``value_policy="sanitise"`` (``DeepcutReport``)."""

    alpha_clamped: int = 0
    colour_nan_zeroed: int = 0
    colour_inf_clamped: int = 0
    zback_raised: int = 0

    @classmethod
    def _from_c(cls, r: DeepcutReport) -> "Report":
        return cls(r.alpha_clamped, r.colour_nan_zeroed, r.colour_inf_clamped, r.zback_raised)


@dataclass(frozen=True)
class Reduction:
    """What an approximating operation saved and the largest error it introduced."""

    samples_in: int
    samples_out: int
    max_error: float

    @classmethod
    def _from_c(cls, r: DeepcutReduction) -> "Reduction":
        return cls(r.samples_in, r.samples_out, r.max_error)


class _Handle:
    """An owned deepcut handle, freed by :meth:`free`, on leaving a ``with`` block, or when
    garbage collected. A freed handle is NULL: deepcut refuses it with
    ``DEEPCUT_STATUS_NULL_ARGUMENT``."""

    _free_name = ""
    _kind = "handle"

    def __init__(self, pointer: int) -> None:
        if not pointer:
            raise ValueError(f"deepcut returned a NULL {self._kind}")
        self._ptr: Optional[int] = int(pointer)

    def free(self) -> None:
        """Releases the deepcut object now; later use raises :class:`deepcut.Error`."""
        ptr, self._ptr = self._ptr, None
        if ptr:
            getattr(lib, self._free_name)(ptr)

    @property
    def freed(self) -> bool:
        return self._ptr is None

    @property
    def _live(self) -> int:
        if self._ptr is None:
            raise _capi.Error(_capi.STATUS_NULL_ARGUMENT, f"this {self._kind} has been freed")
        return self._ptr

    def __del__(self) -> None:
        try:
            self.free()
        except Exception:  # interpreter shutdown: the library may already be gone
            pass

    def __enter__(self):
        return self

    def __exit__(self, *exc: object) -> None:
        self.free()

    @classmethod
    def _wrap(cls, pointer: Optional[int]):
        """A handle of this class around ``pointer``, which deepcut returned (NULL refused)."""
        self = cls.__new__(cls)
        _Handle.__init__(self, pointer or 0)
        return self


class _Windowed(_Handle):
    """A handle with a data window, read through the C function named ``_window_name``."""

    _window_name = ""

    @property
    def window(self) -> Window:
        """(x_min, y_min, x_max, y_max), inclusive."""
        w = _capi.DeepcutWindow()
        check(getattr(lib, self._window_name)(self._live, ctypes.byref(w)))
        return _window(w)

    @property
    def shape(self) -> Tuple[int, int]:
        """(height, width) of the window."""
        x0, y0, x1, y1 = self.window
        return (y1 - y0 + 1, x1 - x0 + 1)


def _handle(obj: object, cls: type, what: str) -> Optional[int]:
    """The pointer of ``obj`` if it is a ``cls``; anything else is refused before reaching C."""
    if not isinstance(obj, cls):
        raise TypeError(f"{what} must be a deepcut.{cls.__name__}, not {type(obj).__name__}")
    return obj._live  # type: ignore[attr-defined]


def _handles(objs: Iterable[object], cls: type, what: str) -> "ctypes.Array[ctypes.c_void_p]":
    if isinstance(objs, (cls, str, bytes)):
        raise TypeError(f"{what} must be a sequence of deepcut.{cls.__name__}")
    items = [_handle(o, cls, what) for o in objs]
    return (ctypes.c_void_p * len(items))(*items)


def _out() -> ctypes.c_void_p:
    return ctypes.c_void_p()


def _window(w: _capi.DeepcutWindow) -> Window:
    return (w.x_min, w.y_min, w.x_max, w.y_max)


def _strided_view(array: np.ndarray, dtype: np.dtype, what: str) -> np.ndarray:
    """``array`` as is when deepcut can read it in place (``dtype``, native byte order, strides
    > 0 or a single element); otherwise a converted copy."""
    if array.dtype == dtype and array.dtype.isnative and all(s > 0 for s in array.strides[: array.ndim]):
        return array
    if array.size <= 1 and array.dtype == dtype and array.dtype.isnative:
        return array
    if array.dtype.kind not in "fiub" or (dtype.kind == "u" and array.dtype.kind == "f"):
        raise TypeError(f"{what} has dtype {array.dtype}, which deepcut cannot take as {dtype}")
    return np.ascontiguousarray(array, dtype=dtype)


def _counts_array(counts: Any) -> np.ndarray:
    a = np.asarray(counts)
    if a.ndim != 2:
        raise ValueError(f"sample counts must be a 2-D array (height, width), not {a.ndim}-D")
    if a.dtype != np.uint32:
        if a.dtype.kind not in "iu":
            raise TypeError(f"sample counts must be integers, not {a.dtype}")
        if a.size and (a.min() < 0 or a.max() > np.iinfo(np.uint32).max):
            raise ValueError("sample counts must lie in [0, 2^32)")
    return _strided_view(a, np.dtype(np.uint32), "sample counts")


class Image(_Windowed):
    """A deep image held by deepcut (``DeepcutImage``): immutable, channels stored as UINT,
    HALF or FLOAT.

    Make one from NumPy arrays, ``Image(counts, {"Z": z, "A": a, "R": r, ...})``: ``counts`` is
    a (height, width) array of per-pixel sample counts, each channel a 1-D array of every
    sample in pixel order (row-major, a pixel's samples together, as OpenImageIO's
    ``DeepData``). float32, float16 and uint32 arrays with native byte order and positive
    strides are read in place by deepcut, which copies them into its own storage during the
    call (there is no intermediate NumPy copy); other dtypes are converted first. Channels
    keep their dtype as their stored type.

    ``window`` is the data window (default ``(0, 0, width - 1, height - 1)``);
    ``value_policy`` is ``"reject"`` (NaN, alpha outside [0, 1] or Z > ZBack raise
    :class:`deepcut.Error`) or ``"sanitise"`` (repaired and counted in :attr:`report`).
    """

    _free_name = "deepcut_image_free"
    _window_name = "deepcut_image_window"
    _kind = "image"

    report: Report

    def __init__(
        self,
        counts: Any,
        channels: Union[Mapping[str, Any], Sequence[Tuple[str, Any]]],
        window: Optional[Window] = None,
        value_policy: Union[str, int] = "reject",
    ) -> None:
        counts_a = _counts_array(counts)
        height, width = counts_a.shape
        if window is None:
            window = (0, 0, width - 1, height - 1)
        x0, y0, x1, y1 = (int(v) for v in window)
        if (x1 - x0 + 1, y1 - y0 + 1) != (width, height):
            raise ValueError(f"window {window} is {x1 - x0 + 1}x{y1 - y0 + 1} pixels but counts are {width}x{height}")
        total = int(counts_a.sum(dtype=np.uint64))
        items = list(channels.items()) if isinstance(channels, Mapping) else list(channels)
        names: List[bytes] = []
        arrays: List[np.ndarray] = []
        descs = (DeepcutChannel * max(1, len(items)))()
        for i, item in enumerate(items):
            if not (isinstance(item, tuple) and len(item) == 2 and isinstance(item[0], str)):
                raise TypeError("channels must map names to arrays")
            name, values = item
            a = np.asarray(values)
            if a.ndim != 1:
                raise ValueError(f"channel {name!r} must be 1-D (every sample in pixel order), not {a.ndim}-D")
            if a.shape[0] != total:
                raise ValueError(f"channel {name!r} has {a.shape[0]} values but the counts sum to {total} samples")
            if a.dtype in _SAMPLE_TYPES:
                target = a.dtype
            elif a.dtype.kind in "iub":  # integers (ids) are stored as UINT, never rounded
                if a.size and (a.min() < 0 or a.max() > np.iinfo(np.uint32).max):
                    raise ValueError(f"integer channel {name!r} must lie in [0, 2^32)")
                target = np.dtype(np.uint32)
            else:
                target = np.dtype(np.float32)
            a = _strided_view(a, target, f"channel {name!r}")
            arrays.append(a)
            names.append(name.encode("utf-8"))
            d = descs[i]
            d.name = names[-1]
            d.sample_type = _SAMPLE_TYPES[a.dtype]
            d.layout = _LAYOUT_CONTIGUOUS
            # deepcut needs a readable address even for no samples.
            d.data = a.ctypes.data if total else ctypes.addressof(_NO_SAMPLES)
            d.sample_stride = a.strides[0] if total > 1 else a.dtype.itemsize
        desc = DeepcutImageDesc()
        desc.window = _capi.DeepcutWindow(x0, y0, x1, y1)
        desc.counts = counts_a.ctypes.data if counts_a.size else ctypes.addressof(_NO_SAMPLES)
        desc.count_x_stride = counts_a.strides[1] if width > 1 else 4
        desc.count_y_stride = counts_a.strides[0] if height > 1 else 4 * max(width, 1)
        desc.channels = descs
        desc.channel_count = len(items)
        desc.value_policy = _enum(value_policy, VALUE_POLICIES, "value policy")
        report = DeepcutReport()
        out = _out()
        check(lib.deepcut_image_new(ctypes.byref(desc), ctypes.byref(report), ctypes.byref(out)))
        super().__init__(out.value)
        self.report = Report._from_c(report)

    @classmethod
    def _wrap(cls, pointer: Optional[int], report: Optional[Report] = None) -> "Image":
        self = super()._wrap(pointer)
        self.report = report or Report()
        return self

    @classmethod
    def read(
        cls,
        path: PathLike,
        part: Union[None, int, str] = None,
        value_policy: Union[str, int] = "reject",
    ) -> "Image":
        """Reads one deep part of an OpenEXR file: ``part`` is its name, its index, or
        ``None`` for the first deep part."""
        return read(path, part=part, value_policy=value_policy)

    @classmethod
    def from_deepdata(cls, deepdata: Any, window: Window, value_policy: Union[str, int] = "reject") -> "Image":
        """An image from an OpenImageIO ``DeepData`` (see :mod:`deepcut.oiio`)."""
        from .oiio import image_from_deepdata

        return image_from_deepdata(deepdata, window, value_policy=value_policy)

    # -- what is in it

    @property
    def total_samples(self) -> int:
        n = ctypes.c_uint64()
        check(lib.deepcut_image_total_samples(self._live, ctypes.byref(n)))
        return n.value

    @property
    def volume_model(self) -> Optional[str]:
        """The volume model the image records (``"linear"``, ``"exponential"``; a file's
        ``deepcutVolumeModel``), or ``None``. Operations read its volumes under it, else under
        their options' model, so inputs recording different models combine in one call, each
        sample under its own input's model. Setting it (``None`` clears) changes only that."""
        m = ctypes.c_uint32()
        check(lib.deepcut_image_volume_model(self._live, ctypes.byref(m)))
        return {v: k for k, v in MODELS.items()}.get(m.value)

    @volume_model.setter
    def volume_model(self, model: Optional[str]) -> None:
        check(lib.deepcut_image_set_volume_model(self._live, _NO_MODEL if model is None else _enum(model, MODELS, "model")))

    def sample_counts(self) -> np.ndarray:
        """The per-pixel sample counts as a (height, width) uint32 array."""
        h, w = self.shape
        out = np.empty((h, w), dtype=np.uint32)
        check(lib.deepcut_image_sample_counts(self._live, out.ctypes.data, out.size))
        return out

    @property
    def channel_types(self) -> Dict[str, np.dtype]:
        """Each channel's stored type as a NumPy dtype (uint32, float16 or float32)."""
        n = ctypes.c_size_t()
        check(lib.deepcut_image_channel_count(self._live, ctypes.byref(n)))
        out: Dict[str, np.dtype] = {}
        for i in range(n.value):
            name = ctypes.c_char_p()
            sample_type = ctypes.c_uint32()
            check(lib.deepcut_image_channel_info(self._live, i, ctypes.byref(name), ctypes.byref(sample_type)))
            out[(name.value or b"").decode("utf-8")] = _DTYPES[sample_type.value]
        return out

    @property
    def channel_names(self) -> List[str]:
        return list(self.channel_types)

    def channel(self, name: str, dtype: Any = None, out: Optional[np.ndarray] = None) -> np.ndarray:
        """Channel ``name``, every sample in pixel order, written by deepcut straight into a
        new array (or into ``out``, a 1-D array with positive stride). Float channels read as
        float32 (default) or float16 (rounded to nearest even); uint channels as uint32."""
        types = self.channel_types
        if name not in types:
            raise KeyError(f"the image has no channel {name!r} (it has {', '.join(types)})")
        stored = types[name]
        want = np.dtype(dtype) if dtype is not None else (out.dtype if out is not None else stored)
        if stored == np.float16 and dtype is None and out is None:
            want = np.dtype(np.float32)
        if want not in _SAMPLE_TYPES or (want == np.uint32) != (stored == np.uint32):
            raise TypeError(f"channel {name!r} ({stored}) cannot be read as {want}")
        total = self.total_samples
        if out is None:
            out = np.empty(total, dtype=want)
        elif (
            not isinstance(out, np.ndarray)
            or out.ndim != 1
            or out.shape[0] != total
            or out.dtype != want
            or not out.flags.writeable
            or (total > 1 and out.strides[0] <= 0)
        ):
            raise ValueError(f"out must be a writable 1-D {want} array of {total} values with a positive stride")
        d = DeepcutChannel()
        encoded = name.encode("utf-8")
        d.name = encoded
        d.sample_type = _SAMPLE_TYPES[want]
        d.layout = _LAYOUT_CONTIGUOUS
        d.data = out.ctypes.data if total else ctypes.addressof(_NO_SAMPLES_OUT)
        d.sample_stride = out.strides[0] if total > 1 else want.itemsize
        check(lib.deepcut_image_read(self._live, ctypes.byref(d), 1))
        return out

    def channels(self) -> Dict[str, np.ndarray]:
        """Every channel, by name (see :meth:`channel`)."""
        return {n: self.channel(n) for n in self.channel_types}

    def to_deepdata(self) -> Any:
        """An OpenImageIO ``DeepData`` holding this image (see :mod:`deepcut.oiio`)."""
        from .oiio import deepdata_from_image

        return deepdata_from_image(self)

    def write(
        self,
        path: PathLike,
        compression: Union[str, int] = "zips",
        threads: int = 0,
        tiles: Union[None, int, Tuple[int, int]] = None,
    ) -> None:
        """Writes a single-part deep OpenEXR file, scanline or, with ``tiles``, tiled (see
        :func:`deepcut.write`)."""
        write(self, path, compression=compression, threads=threads, tiles=tiles)

    def __repr__(self) -> str:
        if self._ptr is None:
            return "<deepcut.Image (freed)>"
        return f"<deepcut.Image window={self.window} samples={self.total_samples} channels={self.channel_names}>"


# Readable/writable addresses for images with no samples at all.
_NO_SAMPLES = ctypes.c_uint32(0)
_NO_SAMPLES_OUT = ctypes.c_uint32(0)


class Flat(_Windowed):
    """A flat result held by deepcut (``DeepcutFlat``): float channels over a window, and
    the inputs' id (UINT) channels, each pixel holding the id of its front-most visible
    sample (0 where nothing is seen)."""

    _free_name = "deepcut_flat_free"
    _window_name = "deepcut_flat_window"
    _kind = "flat image"

    @property
    def channel_names(self) -> List[str]:
        n = ctypes.c_size_t()
        check(lib.deepcut_flat_channel_count(self._live, ctypes.byref(n)))
        names = []
        for i in range(n.value):
            name = ctypes.c_char_p()
            check(lib.deepcut_flat_channel_name(self._live, i, ctypes.byref(name)))
            names.append((name.value or b"").decode("utf-8"))
        return names

    def channel(self, name: str, out: Optional[np.ndarray] = None) -> np.ndarray:
        """Channel ``name`` as a (height, width) float32 array, written by deepcut straight
        into it (or into ``out``: a writable 2-D float32 array of that shape, any positive
        strides)."""
        h, w = self.shape
        if out is None:
            out = np.empty((h, w), dtype=np.float32)
        elif (
            not isinstance(out, np.ndarray)
            or out.shape != (h, w)
            or out.dtype != np.float32
            or not out.flags.writeable
            or any(s <= 0 for s in out.strides)
        ):
            raise ValueError(f"out must be a writable ({h}, {w}) float32 array with positive strides")
        if out.size == 0:
            return out
        check(lib.deepcut_flat_read(self._live, name.encode("utf-8"), out.ctypes.data, out.strides[1], out.strides[0]))
        return out

    def channels(self) -> Dict[str, np.ndarray]:
        """Every channel, by name."""
        return {n: self.channel(n) for n in self.channel_names}

    @property
    def id_names(self) -> List[str]:
        """The id (UINT) channels; they are not among :attr:`channel_names`."""
        n = ctypes.c_size_t()
        check(lib.deepcut_flat_id_count(self._live, ctypes.byref(n)))
        names = []
        for i in range(n.value):
            name = ctypes.c_char_p()
            check(lib.deepcut_flat_id_name(self._live, i, ctypes.byref(name)))
            names.append((name.value or b"").decode("utf-8"))
        return names

    def ids(self, name: str) -> np.ndarray:
        """Id channel ``name`` as a (height, width) uint32 array."""
        h, w = self.shape
        out = np.empty((h, w), dtype=np.uint32)
        if out.size == 0:
            return out
        check(lib.deepcut_flat_read_ids(self._live, name.encode("utf-8"), out.ctypes.data, out.strides[1], out.strides[0]))
        return out

    def write(self, path: PathLike, half: bool = True) -> None:
        """Writes a scanline OpenEXR file, as half floats (default) or floats."""
        write(self, path, half=half)

    def __repr__(self) -> str:
        if self._ptr is None:
            return "<deepcut.Flat (freed)>"
        return f"<deepcut.Flat window={self.window} channels={self.channel_names}>"


# -- files


def _part_selector(part: Union[None, int, str]) -> Tuple[Optional[bytes], int]:
    """The C ABI's part arguments: a name, else an index (-1: the first deep part)."""
    if isinstance(part, str):
        return part.encode("utf-8"), -1
    if part is None:
        return None, -1
    if isinstance(part, bool) or not isinstance(part, (int, np.integer)) or part < 0:
        raise ValueError(f"part must be a name or an index >= 0, not {part!r}")
    return None, int(part)


def read(path: PathLike, part: Union[None, int, str] = None, value_policy: Union[str, int] = "reject") -> Image:
    """Reads one deep part (scanline or tiled, level 0) of an OpenEXR file: ``part`` is the
    part's name, its index, or ``None`` for the first deep part. Repairs made under
    ``value_policy="sanitise"`` are in the image's ``report``."""
    name, index = _part_selector(part)
    report = DeepcutReport()
    out = _out()
    policy = _enum(value_policy, VALUE_POLICIES, "value policy")
    check(lib.deepcut_read_exr(os.fsencode(path), name, index, policy, ctypes.byref(report), ctypes.byref(out)))
    return Image._wrap(out.value, Report._from_c(report))


def read_flat(path: PathLike) -> Flat:
    """Reads the first flat part of an OpenEXR file (any compression OpenEXR writes): every
    channel as float32 over the part's data window."""
    out = _out()
    check(lib.deepcut_read_flat_exr(os.fsencode(path), ctypes.byref(out)))
    return Flat._wrap(out.value)


def _tile_size(tiles: Union[int, Tuple[int, int]]) -> Tuple[int, int]:
    """``(width, height)`` from one size (square tiles) or a pair, each a C ``uint32_t``."""
    size = (tiles, tiles) if isinstance(tiles, (int, np.integer)) else tuple(tiles)
    if len(size) != 2 or not all(isinstance(v, (int, np.integer)) and not isinstance(v, bool) for v in size):
        raise TypeError(f"tiles must be a size or a (width, height) pair of integers, not {tiles!r}")
    if not all(0 <= v < 2**32 for v in size):
        raise ValueError(f"tile sizes must lie in [0, 2^32), not {tiles!r}")
    return int(size[0]), int(size[1])


def write(
    image: Union[Image, Flat],
    path: PathLike,
    *,
    compression: Union[str, int] = "zips",
    threads: int = 0,
    half: bool = True,
    tiles: Union[None, int, Tuple[int, int]] = None,
) -> None:
    """Writes an OpenEXR file: a deep :class:`Image` as single-part deep scanline, each
    channel in its stored type, with ``compression`` (``"none"``, ``"rle"``, ``"zips"``), or
    deep tiled with ``tiles`` (``(width, height)``, or one size for square tiles: one level,
    the last column and row of tiles partial); a :class:`Flat` as scanline, half floats when
    ``half`` (default) else floats."""
    encoded = os.fsencode(path)
    if isinstance(image, Image):
        c = _enum(compression, COMPRESSIONS, "compression")
        if tiles is None:
            check(lib.deepcut_write_exr(image._live, encoded, c, threads))
        else:
            width, height = _tile_size(tiles)
            check(lib.deepcut_write_exr_tiled(image._live, encoded, c, width, height, threads))
    elif isinstance(image, Flat):
        if tiles is not None:
            raise ValueError("flat files are written as scanlines: tiles are for deep images")
        check(lib.deepcut_write_flat_exr(image._live, encoded, 1 if half else 0))
    else:
        raise TypeError(f"write takes a deepcut.Image or deepcut.Flat, not {type(image).__name__}")


# -- operations


def flatten(image: Image, options: Optional[Options] = None, **opts: Any) -> Flat:
    """Flattens one deep image."""
    c = _options(options, opts)
    out = _out()
    check(lib.deepcut_flatten(_handle(image, Image, "image"), ctypes.byref(c), ctypes.byref(out)))
    return Flat._wrap(out.value)


def merge(images: Sequence[Image], options: Optional[Options] = None, **opts: Any) -> Image:
    """Merges deep images into one tidy deep image (seed eq. 2)."""
    c = _options(options, opts)
    hs = _handles(images, Image, "images")
    out = _out()
    check(lib.deepcut_merge(hs, len(hs), ctypes.byref(c), ctypes.byref(out)))
    return Image._wrap(out.value)


def merge_flat(images: Sequence[Image], options: Optional[Options] = None, **opts: Any) -> Flat:
    """Merges deep images straight to a flat image."""
    c = _options(options, opts)
    hs = _handles(images, Image, "images")
    out = _out()
    check(lib.deepcut_merge_flat(hs, len(hs), ctypes.byref(c), ctypes.byref(out)))
    return Flat._wrap(out.value)


def cutout(image: Image, holdouts: Sequence[Image], options: Optional[Options] = None, **opts: Any) -> Flat:
    """The flat cutout of ``image`` by the ``holdouts`` (seed eq. 1): the cutouts of every
    image of a scene by all the others add up to the merge."""
    c = _options(options, opts)
    hs = _handles(holdouts, Image, "holdouts")
    out = _out()
    check(lib.deepcut_cutout(_handle(image, Image, "image"), hs, len(hs), ctypes.byref(c), ctypes.byref(out)))
    return Flat._wrap(out.value)


def cutout_deep(image: Image, holdouts: Sequence[Image], options: Optional[Options] = None, **opts: Any) -> Image:
    """The deep cutout: a deep image that flattens to :func:`cutout`'s result."""
    c = _options(options, opts)
    hs = _handles(holdouts, Image, "holdouts")
    out = _out()
    check(lib.deepcut_cutout_deep(_handle(image, Image, "image"), hs, len(hs), ctypes.byref(c), ctypes.byref(out)))
    return Image._wrap(out.value)


def tidy(image: Image, options: Optional[Options] = None, **opts: Any) -> Image:
    """Sorts every pixel and combines coincident samples by the coincidence policy."""
    c = _options(options, opts)
    out = _out()
    check(lib.deepcut_tidy(_handle(image, Image, "image"), ctypes.byref(c), ctypes.byref(out)))
    return Image._wrap(out.value)


def _id_ranges(ids: Iterable[Union[int, Tuple[int, int]]]) -> Tuple["ctypes.Array[ctypes.c_uint32]", int]:
    flat: List[int] = []
    for i in ids:
        first, last = (i, i) if isinstance(i, (int, np.integer)) else i
        if not (0 <= int(first) <= int(last) < 2**32):
            raise ValueError(f"id range {first}..{last} is not within 0..2**32-1, first <= last")
        flat += [int(first), int(last)]
    return (ctypes.c_uint32 * max(len(flat), 1))(*flat), len(flat) // 2


def select(
    image: Image,
    ids: Iterable[Union[int, Tuple[int, int]]],
    channel: str = "id",
    holdouts: Sequence[Image] = (),
    deep: bool = False,
    options: Optional[Options] = None,
    **opts: Any,
) -> Union[Flat, Image]:
    """The matte of the objects whose ``channel`` id is in ``ids`` (ids, or inclusive
    ``(first, last)`` ranges): their samples cut out by every other sample and by
    ``holdouts``; flat, or deep with ``deep=True``. The mattes of a partition of the ids add
    up to the flatten."""
    c = _options(options, opts)
    ranges, n = _id_ranges(ids)
    hs = _handles(holdouts, Image, "holdouts")
    out = _out()
    fn = lib.deepcut_select_deep if deep else lib.deepcut_select
    check(fn(_handle(image, Image, "image"), channel.encode("utf-8"), ranges, n, hs, len(hs), ctypes.byref(c), ctypes.byref(out)))
    return Image._wrap(out.value) if deep else Flat._wrap(out.value)


def slice(image: Image, near: float = float("-inf"), far: float = float("inf"), options: Optional[Options] = None, **opts: Any) -> Image:
    """What of ``image`` lies in ``[near, far)``: points with ``near <= Z < far``, volumes cut
    under the model. Slices of a partition of depth merge back to the image."""
    c = _options(options, opts)
    out = _out()
    check(lib.deepcut_slice(_handle(image, Image, "image"), near, far, ctypes.byref(c), ctypes.byref(out)))
    return Image._wrap(out.value)


def crop(image: Union[Image, Flat], window: Window) -> Union[Image, Flat]:
    """``image`` (deep or flat) over the data window ``window`` (x_min, y_min, x_max, y_max),
    inclusive: pixels outside ``image`` are empty (flat: 0, Z +inf), samples of pixels outside
    ``window`` are dropped, the others are copied bit for bit."""
    if len(window) != 4:
        raise ValueError("window must be (x_min, y_min, x_max, y_max)")
    w = _capi.DeepcutWindow(*(int(v) for v in window))
    out = _out()
    if isinstance(image, Flat):
        check(lib.deepcut_flat_crop(_handle(image, Flat, "image"), ctypes.byref(w), ctypes.byref(out)))
        return Flat._wrap(out.value)
    check(lib.deepcut_crop(_handle(image, Image, "image"), ctypes.byref(w), ctypes.byref(out)))
    return Image._wrap(out.value)


FILTERS = {"box": 0, "triangle": 1, "gaussian": 2, "catmull-rom": 3, "mitchell": 4, "lanczos3": 5}


def resize(image: Image, width: int, height: int, filter: str = "triangle", options: Optional[Options] = None, **opts: Any) -> Image:
    """``image`` (point samples, or volumes read linear) resized to ``width`` x ``height`` with ``filter`` (box,
    triangle, gaussian: its flatten is the resized flatten, to float rounding; catmull-rom,
    mitchell, lanczos3: negative weights clamped at 0, see :func:`resize_with_error`)."""
    return resize_with_error(image, width, height, filter, options, **opts)[0]


def resize_with_error(image: Image, width: int, height: int, filter: str = "triangle", options: Optional[Options] = None, **opts: Any) -> Tuple[Image, float]:
    """:func:`resize`, with the error of clamping the filter's negative lobes: the largest
    difference of the flattened result from the true filter on the flattened input (0 for
    box, triangle, gaussian)."""
    c = _options(options, opts)
    out = _out()
    err = ctypes.c_double()
    check(lib.deepcut_resize_with_error(_handle(image, Image, "image"), int(width), int(height), _enum(filter, FILTERS, "filter"), ctypes.byref(c), ctypes.byref(out), ctypes.byref(err)))
    return Image._wrap(out.value), err.value


def sample_counts(image: Image) -> Flat:
    """Samples and volume samples per pixel, as the UINT channels ``samples`` and ``volumes``
    (read them with :meth:`Flat.ids`)."""
    out = _out()
    check(lib.deepcut_sample_counts(_handle(image, Image, "image"), ctypes.byref(out)))
    return Flat._wrap(out.value)


def flat_image(channels: Mapping[str, np.ndarray], origin: Tuple[int, int] = (0, 0)) -> Flat:
    """A flat image from 2-D float32-convertible arrays of one shape (height, width), its
    data window starting at ``origin`` (x, y): a target for :func:`recolour`."""
    if not channels:
        raise ValueError("a flat image needs at least one channel")
    arrays = [np.asarray(a, dtype=np.float32) for a in channels.values()]
    shape = arrays[0].shape
    if len(shape) != 2 or any(a.shape != shape for a in arrays):
        raise ValueError("every channel must be a 2-D array of the same shape")
    h, w = shape
    data = np.ascontiguousarray(np.stack(arrays, axis=-1))
    names = [n.encode("utf-8") for n in channels]
    c_names = (ctypes.c_char_p * len(names))(*names)
    window = _capi.DeepcutWindow(origin[0], origin[1], origin[0] + w - 1, origin[1] + h - 1)
    out = _out()
    check(lib.deepcut_flat_new(ctypes.byref(window), c_names, len(names), data.ctypes.data, ctypes.byref(out)))
    return Flat._wrap(out.value)


def recolour(deep: Image, flat: Flat, match_alpha: bool = False, options: Optional[Options] = None, **opts: Any) -> Tuple[Image, int]:
    """``deep`` given the colour of ``flat``, so that it flattens to it (and to its alpha with
    ``match_alpha``); with the number of pixels that could not be matched."""
    c = _options(options, opts)
    out = _out()
    unmatched = ctypes.c_uint64()
    check(
        lib.deepcut_recolour(
            _handle(deep, Image, "deep"),
            _handle(flat, Flat, "flat"),
            int(bool(match_alpha)),
            ctypes.byref(c),
            ctypes.byref(out),
            ctypes.byref(unmatched),
        )
    )
    return Image._wrap(out.value), unmatched.value


def _parts(count: int, parts: Optional[Sequence[Union[str, int]]]) -> "ctypes.Array[ctypes.c_uint32]":
    if parts is None:
        values = [0] * count
    else:
        if isinstance(parts, str):
            raise TypeError("parts must be a sequence, one per image")
        values = [_enum(p, PARTS, "part") for p in parts]
        if len(values) != count:
            raise ValueError(f"{count} images but {len(values)} parts")
    return (ctypes.c_uint32 * len(values))(*values)


def composite(
    images: Sequence[Image],
    parts: Optional[Sequence[Union[str, int]]] = None,
    options: Optional[Options] = None,
    **opts: Any,
) -> Flat:
    """The general composite to flat: ``parts[i]`` is ``"element"`` (seen) or ``"holdout"``
    (only cuts out what is behind it); default every image an element."""
    c = _options(options, opts)
    hs = _handles(images, Image, "images")
    ps = _parts(len(hs), parts)
    out = _out()
    check(lib.deepcut_composite(hs, ps, len(hs), ctypes.byref(c), ctypes.byref(out)))
    return Flat._wrap(out.value)


def composite_deep(
    images: Sequence[Image],
    parts: Optional[Sequence[Union[str, int]]] = None,
    options: Optional[Options] = None,
    **opts: Any,
) -> Tuple[Image, float]:
    """The general composite to a deep image, and the largest proven error inside any
    stored volume sample (0 where exact; kept below ``tolerance``)."""
    c = _options(options, opts)
    hs = _handles(images, Image, "images")
    ps = _parts(len(hs), parts)
    out = _out()
    bound = ctypes.c_double()
    check(lib.deepcut_composite_deep_bounded(hs, ps, len(hs), ctypes.byref(c), ctypes.byref(out), ctypes.byref(bound)))
    return Image._wrap(out.value), bound.value


def composite_pixel(
    images: Sequence[Image],
    parts: Optional[Sequence[Union[str, int]]],
    x: int,
    y: int,
    names: Sequence[str],
    options: Optional[Options] = None,
    **opts: Any,
) -> Dict[str, float]:
    """One pixel composited in double precision, before any rounding to float: flat channel
    ``names`` (colours, ``A``, ``AR``, ``AG``, ``AB``, ``Z``) to their values."""
    c = _options(options, opts)
    hs = _handles(images, Image, "images")
    ps = _parts(len(hs), parts)
    encoded = [n.encode("utf-8") for n in names]
    cnames = (ctypes.c_char_p * max(1, len(encoded)))(*encoded)
    values = (ctypes.c_double * max(1, len(encoded)))()
    check(lib.deepcut_composite_pixel(hs, ps, len(hs), x, y, ctypes.byref(c), cnames, len(encoded), values))
    return {n: values[i] for i, n in enumerate(names)}


def _reduction(fn_name: str, image: Image, args: Tuple[float, ...], options: Optional[Options], opts: Any):
    c = _options(options, opts)
    out = _out()
    report = DeepcutReduction()
    fn = getattr(lib, fn_name)
    check(fn(_handle(image, Image, "image"), ctypes.byref(c), *args, ctypes.byref(out), ctypes.byref(report)))
    return Image._wrap(out.value), Reduction._from_c(report)


def compress(image: Image, tolerance: float, options: Optional[Options] = None, **opts: Any) -> Tuple[Image, Reduction]:
    """Compresses ``image`` to within ``tolerance`` (finite, > 0) of its accumulated functions
    read under the options' model; the result is to be read with ``model="linear"``.
    (``tolerance`` here is the compression's; the options' own is not used.)"""
    c = _options(options, opts)
    out = _out()
    report = DeepcutReduction()
    check(
        lib.deepcut_compress(
            _handle(image, Image, "image"), ctypes.byref(c), float(tolerance), ctypes.byref(out), ctypes.byref(report)
        )
    )
    return Image._wrap(out.value), Reduction._from_c(report)


def cull(image: Image, alpha_threshold: float = 1.0, options: Optional[Options] = None, **opts: Any):
    """Drops every sample entirely behind the depth where the accumulated alpha reaches
    ``alpha_threshold`` in every lane (1: only what is hidden; the flat result is unchanged).
    Returns ``(image, Reduction)``."""
    return _reduction("deepcut_cull", image, (float(alpha_threshold),), options, opts)


def drop_transparent(image: Image, alpha_threshold: float, options: Optional[Options] = None, **opts: Any):
    """Drops every sample whose alpha is below ``alpha_threshold`` in every lane. Returns
    ``(image, Reduction)``."""
    return _reduction("deepcut_drop_transparent", image, (float(alpha_threshold),), options, opts)


def consolidate(
    image: Image, depth_tolerance: float, alpha_tolerance: float, options: Optional[Options] = None, **opts: Any
):
    """Combines runs of point samples within ``depth_tolerance`` of the run's front into their
    exact composite at the front, the accumulated alpha changing by at most
    ``alpha_tolerance``. Returns ``(image, Reduction)``."""
    return _reduction(
        "deepcut_consolidate", image, (float(depth_tolerance), float(alpha_tolerance)), options, opts
    )


def set_memory_limit(limit: int) -> int:
    """Sets the largest single buffer deepcut allocates (process-wide); returns the previous
    limit."""
    previous = ctypes.c_uint64()
    check(lib.deepcut_set_memory_limit(int(limit), ctypes.byref(previous)))
    return previous.value


def version() -> str:
    """The library's version, such as ``"0.1.0"``."""
    return lib.deepcut_version().decode()
