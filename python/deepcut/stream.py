"""Files a block of rows at a time, for frames larger than memory: :class:`Reader` decodes
any rows of a deep part (reading only their chunks), :class:`DeepWriter` and
:class:`FlatWriter` take rows top to bottom and write what :func:`deepcut.write` would write
for the whole image; the file takes its name at ``finish()``."""

from __future__ import annotations

import ctypes
import os
from typing import Optional, Union

from . import _capi
from ._capi import DeepcutReport, check, lib
from .images import COMPRESSIONS, VALUE_POLICIES, Flat, Image, Report, Window, _enum, _handle, _Handle, _out, _part_selector, _Windowed

PathLike = Union[str, "os.PathLike[str]"]


class Reader(_Windowed):
    """An open deep part of a file (``DeepcutReader``)."""

    _free_name = "deepcut_reader_free"
    _window_name = "deepcut_reader_window"
    _kind = "reader"

    def __init__(self, path: PathLike, part: Union[None, int, str] = None) -> None:
        name, index = _part_selector(part)
        out = _out()
        check(lib.deepcut_reader_open(os.fsencode(path), name, index, ctypes.byref(out)))
        super().__init__(out.value or 0)

    def sample_bytes(self, y_begin: int, y_end: int) -> int:
        """Unpacked sample bytes of rows ``[y_begin, y_end)``: what reading them holds."""
        n = ctypes.c_uint64()
        check(lib.deepcut_reader_sample_bytes(self._live, y_begin, y_end, ctypes.byref(n)))
        return n.value

    def read_rows(self, y_begin: int, y_end: int, value_policy: Union[str, int] = "reject", threads: int = 0) -> Image:
        """Rows ``[y_begin, y_end)`` (absolute) over the part's columns; rows outside its
        window are empty, so the blocks of several inputs line up."""
        report = DeepcutReport()
        out = _out()
        policy = _enum(value_policy, VALUE_POLICIES, "value policy")
        check(lib.deepcut_reader_read_rows(self._live, y_begin, y_end, policy, threads, ctypes.byref(report), ctypes.byref(out)))
        return Image._wrap(out.value, Report._from_c(report))


def _window(w: Window) -> _capi.DeepcutWindow:
    return _capi.DeepcutWindow(*w)


class DeepWriter(_Handle):
    """A deep scanline file written top to bottom (``DeepcutDeepWriter``); ``like`` gives
    the channels. ``deep_image_state`` is None (none recorded) or 0..3 (messy to tidy)."""

    _free_name = "deepcut_deep_writer_free"
    _kind = "deep writer"

    def __init__(
        self,
        path: PathLike,
        window: Window,
        like: Image,
        compression: Union[str, int] = "zips",
        display: Optional[Window] = None,
        deep_image_state: Optional[int] = None,
        threads: int = 0,
    ) -> None:
        out = _out()
        w = _window(window)
        d = ctypes.byref(_window(display)) if display is not None else None
        state = -1 if deep_image_state is None else int(deep_image_state)
        check(
            lib.deepcut_deep_writer_create(
                os.fsencode(path), ctypes.byref(w), _handle(like, Image, "like"),
                _enum(compression, COMPRESSIONS, "compression"), d, state, threads, ctypes.byref(out),
            )
        )
        super().__init__(out.value or 0)
        self.window = window

    def write(self, rows: Image) -> None:
        """The next rows, over the file's columns, with its channels."""
        check(lib.deepcut_deep_writer_write(self._live, _handle(rows, Image, "rows")))

    def set_state(self, deep_image_state: int) -> None:
        check(lib.deepcut_deep_writer_set_state(self._live, int(deep_image_state)))

    def finish(self) -> None:
        """Completes the file and gives it its name (nothing is left on failure)."""
        check(lib.deepcut_deep_writer_finish(self._live))


class FlatWriter(_Handle):
    """A flat scanline file written top to bottom (``DeepcutFlatWriter``); ``like`` gives the
    channels, written as half floats when ``half`` else floats."""

    _free_name = "deepcut_flat_writer_free"
    _kind = "flat writer"

    def __init__(self, path: PathLike, window: Window, like: Flat, half: bool = True, display: Optional[Window] = None, threads: int = 0) -> None:
        out = _out()
        w = _window(window)
        d = ctypes.byref(_window(display)) if display is not None else None
        check(
            lib.deepcut_flat_writer_create(
                os.fsencode(path), ctypes.byref(w), _handle(like, Flat, "like"), int(bool(half)), d, threads, ctypes.byref(out)
            )
        )
        super().__init__(out.value or 0)
        self.window = window

    def write(self, rows: Flat) -> None:
        check(lib.deepcut_flat_writer_write(self._live, _handle(rows, Flat, "rows")))

    def finish(self) -> None:
        check(lib.deepcut_flat_writer_finish(self._live))
