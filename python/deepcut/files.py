"""Files in, files out: what the ``deepcut`` command does, as calls over paths.

Each call reads its inputs a block of rows at a time (``block_rows``), handles every deep part
of a multipart input, carries the first input's header attributes, and writes its outputs
whole or not at all: a call that fails or is stopped leaves every existing output untouched.

Every call takes these keyword arguments (the fields of ``DeepcutFileOptions``):

- ``model``: ``None`` (default: each input under the model its file records, exponential when
  none), ``"exponential"`` or ``"linear"`` (every input under it);
- ``part``: ``None`` (the first deep part, and every deep part of a multipart first input,
  each written to a part of the same name), a part's index or its name;
- ``value_policy``: ``"reject"`` (default) or ``"sanitise"`` (repairs counted in
  :attr:`Summary.repaired`);
- ``block_rows``: ``None`` (default: blocks of about ``DEEPCUT_DEFAULT_BLOCK_BYTES`` of input
  samples), ``0`` (the whole image at once) or a number of rows; results do not depend on it;
- ``compression`` of deep outputs: ``"zips"`` (default), ``"rle"``, ``"none"``;
- ``tiles``: ``None`` (default: deep outputs stored as the first input is), ``"scanlines"``,
  or ``(width, height)`` (one size for square tiles);
- ``flat_type``: ``None`` (default: each flat channel in its inputs' type), ``"half"`` or
  ``"float"``;
- ``empty_depth``: the flattened depth where nothing is seen (default ``None``: +inf);
- ``record_state``: ``True`` records in deep outputs the ``deepImageState`` their data have
  (default ``False``: none, as OpenImageIO writes; some readers refuse the attribute);
- the compositing options ``coincidence``, ``depth``, ``threads``, ``tolerance``,
  ``subpixel``, ``subpixel_filter``, as :class:`deepcut.Options` takes them;
- ``progress``: a callable given each :class:`Event` (stages, blocks, warnings, notes) on the
  calling thread. Returning ``False`` stops the call, which then raises :class:`deepcut.Error`
  with ``status_name == "DEEPCUT_STATUS_CANCELLED"``; returning anything else (``None``
  included) goes on. An exception it raises stops the call too and is raised again once the
  call has returned.

Each returns a :class:`Summary`.

>>> import deepcut
>>> deepcut.files.merge(["Balls.exr", "Leaves.exr", "Trunks.exr"], "merged.exr",
...                     flat="merged-flat.exr", progress=print)  # doctest: +SKIP
"""

from __future__ import annotations

import ctypes
import math
import os
from dataclasses import dataclass
from typing import Any, Callable, Iterable, Optional, Sequence, Tuple, Union

from . import _capi
from ._capi import DeepcutFileOptions, DeepcutFileSummary, DeepcutProgressCallback, DeepcutReduceSteps, check, lib
from . import pointcloud as _points
from . import transforms as _transforms
from .images import (
    COMPRESSIONS,
    FILTERS,
    MODELS,
    VALUE_POLICIES,
    PathLike,
    Reduction,
    Report,
    Window,
    _NO_MODEL,
    _enum,
    _id_ranges,
    _options,
    _part_selector,
    _tile_size,
)

__all__ = [
    "EVENT_KINDS",
    "FLAT_TYPES",
    "LAYOUTS",
    "Event",
    "Summary",
    "compress",
    "counts",
    "crop",
    "cutout",
    "deepen",
    "depth_transform",
    "flatten",
    "grade",
    "keymix",
    "merge",
    "points",
    "recolour",
    "reduce",
    "resize",
    "select",
    "shadow",
    "slice",
    "tidy",
    "translate",
]

# DeepcutFileLayout, DeepcutFlatType, DeepcutEventKind.
LAYOUTS = {"as-input": 0, "scanlines": 1, "tiles": 2}
FLAT_TYPES = {"as-input": 0, "half": 1, "float": 2}
EVENT_KINDS = {"progress": 0, "warning": 1, "note": 2}
_KIND_NAMES = {v: k for k, v in EVENT_KINDS.items()}


@dataclass(frozen=True)
class Event:
    """One report of a running file call: ``kind`` is ``"progress"`` (a stage began or a block
    of rows is read), ``"warning"`` (what the files say is not what was asked) or ``"note"``;
    ``text`` says what, for a person; ``done`` of ``total`` rows are written, over every part
    (``total`` 0 while not known)."""

    kind: str
    text: str
    done: int
    total: int


@dataclass(frozen=True)
class Summary:
    """What a finished file call did (``DeepcutFileSummary``); each call fills the fields that
    apply to it, the others are 0.

    ``input_samples`` read over every input and part, ``output_samples`` written to the deep
    output, ``parts`` processed, ``repaired`` under ``value_policy="sanitise"``;
    ``reduction``: what compress (and shadow, resize with ``compress=``) saved and cost, or
    reduce's whole reduction, and ``steps`` each reduce step run; ``count``: the pixels
    recolour could not match, or the ids select's names gave; ``clamp_error``: the error of
    resize clamping its filter's negative lobes."""

    input_samples: int
    output_samples: int
    parts: int
    repaired: Report
    reduction: Reduction
    steps: Tuple[Reduction, ...]
    count: int
    clamp_error: float

    @classmethod
    def _from_c(cls, s: DeepcutFileSummary) -> "Summary":
        return cls(
            s.input_samples,
            s.output_samples,
            s.parts,
            Report._from_c(s.repaired),
            Reduction._from_c(s.reduction),
            tuple(Reduction._from_c(s.steps[k]) for k in range(min(s.step_count, len(s.steps)))),
            s.count,
            s.clamp_error,
        )


Progress = Callable[[Event], Any]
# A NULL DeepcutProgressCallback (ctypes takes no None for a function pointer argument).
_NO_CALLBACK = DeepcutProgressCallback()


def _file_options(
    model: Union[None, str, int] = None,
    part: Union[None, int, str] = None,
    value_policy: Union[str, int] = "reject",
    block_rows: Optional[int] = None,
    compression: Union[str, int] = "zips",
    tiles: Union[None, str, int, Tuple[int, int]] = None,
    flat_type: Union[None, str, int] = None,
    empty_depth: Optional[float] = None,
    record_state: bool = False,
    **compositing: Any,
) -> DeepcutFileOptions:
    """The C file options from the keyword arguments (the compositing ones through
    :func:`deepcut.images._options`, which refuses unknown names)."""
    o = DeepcutFileOptions()
    check(lib.deepcut_file_options_default(ctypes.byref(o)))
    o.options = _options(None, compositing)
    o.model = _NO_MODEL if model is None else _enum(model, MODELS, "model")
    o.part_name, o.part_index = _part_selector(part)
    o.value_policy = _enum(value_policy, VALUE_POLICIES, "value policy")
    if block_rows is None:
        o.block_rows = -1
    elif isinstance(block_rows, bool) or not isinstance(block_rows, int) or block_rows < 0:
        raise ValueError(f"block_rows must be None or an integer >= 0, not {block_rows!r}")
    else:
        o.block_rows = block_rows
    o.compression = _enum(compression, COMPRESSIONS, "compression")
    if tiles is None:
        o.layout = LAYOUTS["as-input"]
    elif isinstance(tiles, str):
        if tiles != "scanlines":
            raise ValueError(f'tiles must be None, "scanlines" or (width, height), not {tiles!r}')
        o.layout = LAYOUTS["scanlines"]
    else:
        o.layout = LAYOUTS["tiles"]
        o.tile_width, o.tile_height = _tile_size(tiles)
    o.flat_type = FLAT_TYPES["as-input"] if flat_type is None else _enum(flat_type, FLAT_TYPES, "flat type")
    o.empty_depth = math.inf if empty_depth is None else float(empty_depth)
    o.record_state = 1 if record_state else 0
    return o


class _Callback:
    """The C callback around a Python one: nothing it raises reaches C; once it has stopped
    (or raised) the call is told to stop at every later event."""

    def __init__(self, progress: Progress) -> None:
        if not callable(progress):
            raise TypeError(f"progress must be callable, not {type(progress).__name__}")
        self.progress = progress
        self.error: Optional[BaseException] = None
        self.stopped = False
        self.c = DeepcutProgressCallback(self._call)  # kept alive for the call

    def _call(self, event: Any, _user_data: Any) -> int:
        if not self.stopped:
            try:
                e = event.contents
                text = (e.text or b"").decode("utf-8", "replace")
                answer = self.progress(Event(_KIND_NAMES.get(e.kind, str(e.kind)), text, e.done, e.total))
                self.stopped = answer is not None and not answer
            except BaseException as error:  # KeyboardInterrupt too: stop, raise it afterwards
                self.error = error
                self.stopped = True
        return 1 if self.stopped else 0


def _run(name: str, args: Sequence[Any], progress: Optional[Progress], options: dict) -> Summary:
    """Calls ``deepcut_file_<name>(*args, options, callback, NULL, &summary)``; raises what the
    callback raised, else :class:`deepcut.Error` for a failed status."""
    o = _file_options(**options)
    callback = _Callback(progress) if progress is not None else None
    summary = DeepcutFileSummary()
    status = getattr(lib, f"deepcut_file_{name}")(
        *args, ctypes.byref(o), callback.c if callback else _NO_CALLBACK, None, ctypes.byref(summary)
    )
    if callback is not None and callback.error is not None:
        raise callback.error
    check(status)
    return Summary._from_c(summary)


def _path(path: PathLike) -> bytes:
    return os.fsencode(path)


def _optional(path: Optional[PathLike]) -> Optional[bytes]:
    return None if path is None else os.fsencode(path)


def _paths(paths: Iterable[PathLike], what: str) -> Tuple["ctypes.Array[ctypes.c_char_p]", int]:
    if isinstance(paths, (str, bytes, os.PathLike)):
        raise TypeError(f"{what} must be a sequence of paths, not one path")
    encoded = [os.fsencode(p) for p in paths]
    return (ctypes.c_char_p * max(1, len(encoded)))(*encoded), len(encoded)


def flatten(input: PathLike, output: PathLike, *, progress: Optional[Progress] = None, **options: Any) -> Summary:
    """Flattens the deep file ``input`` into the flat file ``output``."""
    return _run("flatten", [_path(input), _path(output)], progress, options)


def merge(
    inputs: Sequence[PathLike],
    deep: Optional[PathLike] = None,
    flat: Optional[PathLike] = None,
    *,
    progress: Optional[Progress] = None,
    **options: Any,
) -> Summary:
    """Merges the deep files ``inputs`` into the deep file ``deep`` and/or the flat file
    ``flat`` (one at least)."""
    paths, n = _paths(inputs, "inputs")
    return _run("merge", [paths, n, _optional(deep), _optional(flat)], progress, options)


def cutout(
    input: PathLike,
    holdouts: Sequence[PathLike],
    flat: Optional[PathLike] = None,
    deep: Optional[PathLike] = None,
    *,
    progress: Optional[Progress] = None,
    **options: Any,
) -> Summary:
    """Cuts the deep file ``input`` out by the ``holdouts`` into the flat file ``flat`` and/or
    the deep file ``deep`` (one at least)."""
    paths, n = _paths(holdouts, "holdouts")
    return _run("cutout", [_path(input), paths, n, _optional(flat), _optional(deep)], progress, options)


def tidy(input: PathLike, output: PathLike, *, progress: Optional[Progress] = None, **options: Any) -> Summary:
    """Sorts and combines coincident and overlapping samples into the tidy deep file ``output``."""
    return _run("tidy", [_path(input), _path(output)], progress, options)


def compress(
    input: PathLike, tolerance: float, output: PathLike, *, progress: Optional[Progress] = None, **options: Any
) -> Summary:
    """Compresses ``input`` to within ``tolerance`` of its accumulated functions into
    ``output`` (recorded as the linear model); :attr:`Summary.reduction` is what it saved and
    cost. (``tolerance`` is the compression's; the compositing one is not taken here.)"""
    return _run("compress", [_path(input), float(tolerance), _path(output)], progress, options)


def _step(value: Optional[float], what: str) -> float:
    if value is None:
        return -1.0
    v = float(value)
    if not v >= 0.0:
        raise ValueError(f"{what} must be >= 0, not {value!r}")
    return v


def reduce(
    input: PathLike,
    output: PathLike,
    *,
    cull: Optional[float] = None,
    drop: Optional[float] = None,
    consolidate: Union[None, float, Tuple[float, float]] = None,
    progress: Optional[Progress] = None,
    **options: Any,
) -> Summary:
    """Removes samples of ``input`` into ``output`` by the steps given, in this order: ``cull``
    (what lies behind the depth where alpha reaches it), ``drop`` (samples whose alpha is
    below it), ``consolidate`` (runs of points less than ``depth`` behind their front made one
    point, the accumulated alpha raised by at most ``alpha``: ``(depth, alpha)``, or ``depth``
    alone for no limit). :attr:`Summary.steps` holds each step run, :attr:`Summary.reduction`
    the whole."""
    steps = DeepcutReduceSteps(_step(cull, "cull"), _step(drop, "drop"), -1.0, 1.0)
    if consolidate is not None:
        depth, alpha = (consolidate, 1.0) if isinstance(consolidate, (int, float)) else consolidate
        steps.consolidate_depth = _step(depth, "the consolidate depth")
        steps.consolidate_alpha = _step(alpha, "the consolidate alpha")
    return _run("reduce", [_path(input), ctypes.byref(steps), _path(output)], progress, options)


def select(
    input: PathLike,
    flat: Optional[PathLike] = None,
    deep: Optional[PathLike] = None,
    *,
    ids: Iterable[Union[int, Tuple[int, int]]] = (),
    names: Sequence[str] = (),
    channel: Optional[str] = None,
    holdouts: Sequence[PathLike] = (),
    progress: Optional[Progress] = None,
    **options: Any,
) -> Summary:
    """The matte of the objects of ``input`` whose id (in ``channel``, ``None``: the default
    channel) is in ``ids`` (ids, or inclusive ``(first, last)`` ranges) or is named by one of
    the ``names`` patterns (``*`` any run of characters) in the file's manifests, cut out by
    every other sample and the ``holdouts``, into the flat file ``flat`` and/or the deep file
    ``deep``; :attr:`Summary.count` is the ids the names gave."""
    ranges, n_ranges = _id_ranges(ids)
    if isinstance(names, str):
        raise TypeError("names must be a sequence of patterns, not one string")
    encoded = [s.encode("utf-8") for s in names]
    c_names = (ctypes.c_char_p * max(1, len(encoded)))(*encoded)
    paths, n = _paths(holdouts, "holdouts")
    c_channel = None if channel is None else channel.encode("utf-8")
    args = [_path(input), ranges, n_ranges, c_names, len(encoded), c_channel, paths, n, _optional(flat), _optional(deep)]
    return _run("select", args, progress, options)


def slice(
    input: PathLike,
    near: float,
    far: float,
    deep: Optional[PathLike] = None,
    flat: Optional[PathLike] = None,
    *,
    progress: Optional[Progress] = None,
    **options: Any,
) -> Summary:
    """What of ``input`` lies in ``[near, far)`` into the deep file ``deep`` and/or its flatten
    ``flat`` (one at least)."""
    args = [_path(input), float(near), float(far), _optional(deep), _optional(flat)]
    return _run("slice", args, progress, options)


def recolour(
    input: PathLike,
    source: PathLike,
    output: PathLike,
    *,
    match_alpha: bool = False,
    progress: Optional[Progress] = None,
    **options: Any,
) -> Summary:
    """Gives the samples of ``input`` the colour of the flat file ``source`` (with
    ``match_alpha``, its alpha too) into ``output``; :attr:`Summary.count` is the pixels that
    could not be matched."""
    args = [_path(input), _path(source), int(bool(match_alpha)), _path(output)]
    return _run("recolour", args, progress, options)


def resize(
    input: PathLike,
    output: PathLike,
    *,
    size: Optional[Tuple[int, int]] = None,
    scale: Optional[float] = None,
    filter: str = "triangle",
    compress: Optional[float] = None,
    progress: Optional[Progress] = None,
    **options: Any,
) -> Summary:
    """Resizes ``input`` to ``size`` (``(width, height)``) or by ``scale`` (one of them) with
    ``filter`` (as :func:`deepcut.resize`) into ``output``, compressed to within ``compress``
    when given (recorded as the linear model). The image is held whole in memory.
    :attr:`Summary.clamp_error` is the error of clamping negative lobes,
    :attr:`Summary.reduction` the compression's."""
    if (size is None) == (scale is None):
        raise TypeError("resize takes one of size=(width, height) and scale=")
    width, height = (0, 0) if size is None else (int(size[0]), int(size[1]))
    if size is not None and not (0 < width < 2**32 and 0 < height < 2**32):
        raise ValueError(f"size must be two integers > 0, not {size!r}")
    tolerance = 0.0 if compress is None else float(compress)
    if compress is not None and not tolerance > 0.0:
        raise ValueError(f"compress must be a tolerance > 0, not {compress!r}")
    args = [
        _path(input),
        width,
        height,
        1.0 if scale is None else float(scale),
        _enum(filter, FILTERS, "filter"),
        tolerance,
        _path(output),
    ]
    return _run("resize", args, progress, options)


def crop(input: PathLike, window: Window, output: PathLike, *, progress: Optional[Progress] = None, **options: Any) -> Summary:
    """``input`` over ``window`` (x_min, y_min, x_max, y_max, inclusive: smaller, larger or
    elsewhere), samples copied bit for bit, into ``output``."""
    if len(window) != 4:
        raise ValueError("window must be (x_min, y_min, x_max, y_max)")
    w = _capi.DeepcutWindow(*(int(v) for v in window))
    return _run("crop", [_path(input), w, _path(output)], progress, options)


def counts(input: PathLike, output: PathLike, *, progress: Optional[Progress] = None, **options: Any) -> Summary:
    """The flat map of samples and volume samples per pixel of ``input`` (UINT channels
    ``samples`` and ``volumes``) into ``output``."""
    return _run("counts", [_path(input), _path(output)], progress, options)


def shadow(
    inputs: Sequence[PathLike],
    output: PathLike,
    *,
    compress: Optional[float] = None,
    progress: Optional[Progress] = None,
    **options: Any,
) -> Summary:
    """The deep shadow map of the deep files ``inputs`` into ``output``, compressed to within
    ``compress`` of its transmittance when given (:attr:`Summary.reduction`). The inputs are
    read whole."""
    paths, n = _paths(inputs, "inputs")
    tolerance = 0.0 if compress is None else float(compress)
    if compress is not None and not tolerance > 0.0:
        raise ValueError(f"compress must be a tolerance > 0, not {compress!r}")
    return _run("shadow", [paths, n, tolerance, _path(output)], progress, options)


def deepen(
    input: PathLike,
    output: PathLike,
    *,
    z: Optional[float] = None,
    thickness: float = 0.0,
    model: Union[str, int] = "exponential",
    keep_empty: bool = False,
    progress: Optional[Progress] = None,
    **options: Any,
) -> Summary:
    """Makes the flat file ``input`` deep into ``output`` (as :func:`deepcut.deepen`: ``model``
    is the one its volumes are read with, recorded on the output), each channel in its stored
    type, the display window and attributes carried, written a block of rows at a time."""
    how = _transforms._deepen_settings(z, thickness, model, keep_empty)
    return _run("deepen", [_path(input), ctypes.byref(how), _path(output)], progress, options)


def translate(
    input: PathLike,
    output: PathLike,
    dx: float,
    dy: float,
    *,
    filter: str = "triangle",
    progress: Optional[Progress] = None,
    **options: Any,
) -> Summary:
    """Moves ``input`` by (``dx``, ``dy``) pixels into ``output``: by whole pixels a block of
    rows at a time, every sample bit for bit; by a fraction resampled with ``filter`` (as
    :func:`deepcut.translate`), the image held in memory."""
    args = [_path(input), float(dx), float(dy), _enum(filter, FILTERS, "filter"), _path(output)]
    return _run("translate", args, progress, options)


def depth_transform(
    input: PathLike,
    output: PathLike,
    scale: float = 1.0,
    offset: float = 0.0,
    *,
    progress: Optional[Progress] = None,
    **options: Any,
) -> Summary:
    """Makes every depth of ``input`` ``z * scale + offset`` (``scale`` above 0) into
    ``output``, a block of rows at a time."""
    return _run("depth_transform", [_path(input), float(scale), float(offset), _path(output)], progress, options)


def grade(
    input: PathLike,
    output: PathLike,
    *,
    gain: Any = 1.0,
    offset: Any = 0.0,
    gamma: Any = 1.0,
    saturation: float = 1.0,
    near: float = -math.inf,
    far: float = math.inf,
    near_ramp: float = 0.0,
    far_ramp: float = 0.0,
    mix: float = 1.0,
    mask: Optional[PathLike] = None,
    mask_channel: str = "A",
    progress: Optional[Progress] = None,
    **options: Any,
) -> Summary:
    """Grades ``input`` by depth (as :func:`deepcut.grade`) into ``output``, a block of rows at
    a time; with ``mask`` (a flat file of the input's frame, covering its data window) weighted
    by its channel ``mask_channel``."""
    g = _transforms._grade_settings(gain, offset, gamma, saturation, near, far, near_ramp, far_ramp, mix)
    args = [_path(input), ctypes.byref(g), _optional(mask), mask_channel.encode("utf-8"), _path(output)]
    return _run("grade", args, progress, options)


def keymix(
    a: PathLike,
    b: PathLike,
    output: PathLike,
    *,
    mask: PathLike,
    mask_channel: str = "A",
    progress: Optional[Progress] = None,
    **options: Any,
) -> Summary:
    """``a`` where channel ``mask_channel`` of the flat file ``mask`` is 1, ``b`` where it is 0
    (as :func:`deepcut.keymix`), into ``output``, both inputs a block of rows at a time; the
    mask of A's frame, covering both data windows."""
    args = [_path(a), _path(b), _path(mask), mask_channel.encode("utf-8"), _path(output)]
    return _run("keymix", args, progress, options)


def points(
    input: PathLike,
    output: PathLike,
    *,
    camera: Optional["_points.Camera"] = None,
    progress: Optional[Progress] = None,
    **options: Any,
) -> Summary:
    """The samples of ``input`` (one part) as points in world space into the PLY file
    ``output``, a block of rows at a time: through ``camera``'s matrices over the file's
    display window, or the camera its header records (``worldToCamera``, ``worldToNDC``;
    without one :class:`deepcut.Error` names them). :attr:`Summary.count` is the points
    written."""
    c = None
    if camera is not None:
        if not isinstance(camera, _points.Camera):
            raise TypeError(f"camera must be a deepcut.Camera, not {type(camera).__name__}")
        c = ctypes.byref(camera._to_c())
    return _run("points", [_path(input), c, _path(output)], progress, options)
