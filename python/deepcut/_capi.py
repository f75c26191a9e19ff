"""The C ABI of libdeepcut (include/deepcut.h) through ctypes.

The library is loaded with ``ctypes.CDLL``, which releases the GIL for the duration of every
foreign call, so long operations (merges, cutouts, file reads) let other Python threads run.
deepcut's last-error message is thread-local on the C side; it is read right after the failing
call on the same thread, so concurrent calls from several threads do not mix their messages.
"""

from __future__ import annotations

import ctypes
import os
import sys
from ctypes import (
    CFUNCTYPE,
    POINTER,
    Structure,
    c_char_p,
    c_double,
    c_float,
    c_int32,
    c_int64,
    c_size_t,
    c_ssize_t,
    c_uint32,
    c_uint64,
    c_void_p,
)
from pathlib import Path
from typing import Optional

__all__ = ["lib", "library_path", "check"]


class DeepcutOptions(Structure):
    _fields_ = [
        ("model", c_uint32),
        ("coincidence", c_uint32),
        ("depth", c_uint32),
        ("threads", c_uint32),
        ("tolerance", c_double),
        ("subpixel", c_uint32),
        ("subpixel_filter", c_uint32),
    ]


class DeepcutReduction(Structure):
    _fields_ = [("samples_in", c_uint64), ("samples_out", c_uint64), ("max_error", c_double)]


class DeepcutReport(Structure):
    _fields_ = [
        ("alpha_clamped", c_uint64),
        ("colour_nan_zeroed", c_uint64),
        ("colour_inf_clamped", c_uint64),
        ("zback_raised", c_uint64),
    ]


class DeepcutWindow(Structure):
    _fields_ = [("x_min", c_int32), ("y_min", c_int32), ("x_max", c_int32), ("y_max", c_int32)]


class DeepcutChannel(Structure):
    _fields_ = [
        ("name", c_char_p),
        ("sample_type", c_uint32),
        ("layout", c_uint32),
        ("data", c_void_p),
        ("sample_stride", c_ssize_t),
        ("pixel_pointers", c_void_p),
        ("pointer_x_stride", c_ssize_t),
        ("pointer_y_stride", c_ssize_t),
    ]


class DeepcutImageDesc(Structure):
    _fields_ = [
        ("window", DeepcutWindow),
        ("counts", c_void_p),
        ("count_x_stride", c_ssize_t),
        ("count_y_stride", c_ssize_t),
        ("channels", POINTER(DeepcutChannel)),
        ("channel_count", c_size_t),
        ("value_policy", c_uint32),
    ]


class DeepcutFileOptions(Structure):
    _fields_ = [
        ("options", DeepcutOptions),
        ("model", c_uint32),
        ("part_name", c_char_p),
        ("part_index", c_int64),
        ("value_policy", c_uint32),
        ("block_rows", c_int64),
        ("compression", c_uint32),
        ("layout", c_uint32),
        ("tile_width", c_uint32),
        ("tile_height", c_uint32),
        ("flat_type", c_uint32),
        ("empty_depth", c_float),
        ("record_state", c_uint32),
    ]


class DeepcutEvent(Structure):
    _fields_ = [("kind", c_uint32), ("text", c_char_p), ("done", c_uint64), ("total", c_uint64)]


class DeepcutFileSummary(Structure):
    _fields_ = [
        ("input_samples", c_uint64),
        ("output_samples", c_uint64),
        ("parts", c_uint32),
        ("repaired", DeepcutReport),
        ("reduction", DeepcutReduction),
        ("steps", DeepcutReduction * 3),
        ("step_count", c_uint32),
        ("count", c_uint64),
        ("clamp_error", c_double),
    ]


class DeepcutReduceSteps(Structure):
    _fields_ = [
        ("cull", c_double),
        ("drop", c_double),
        ("consolidate_depth", c_double),
        ("consolidate_alpha", c_double),
    ]


class DeepcutDeepen(Structure):
    _fields_ = [
        ("depth_from", c_uint32),
        ("depth", c_float),
        ("thickness", c_float),
        ("model", c_uint32),
        ("keep_empty", c_uint32),
    ]


class DeepcutGrade(Structure):
    _fields_ = [
        ("gain", c_float * 3),
        ("offset", c_float * 3),
        ("gamma", c_float * 3),
        ("saturation", c_float),
        ("near", c_float),
        ("far", c_float),
        ("near_ramp", c_float),
        ("far_ramp", c_float),
        ("mix", c_float),
    ]


class DeepcutCamera(Structure):
    _fields_ = [
        ("world_to_camera", c_double * 16),
        ("world_to_ndc", c_double * 16),
        ("display", DeepcutWindow),
    ]


class DeepcutManifestGroup(Structure):
    _fields_ = [
        ("channels", c_char_p),
        ("components", c_char_p),
        ("hash_scheme", c_char_p),
        ("encoding_scheme", c_char_p),
        ("lifetime", c_uint32),
        ("entry_count", c_size_t),
    ]


# The progress callback of the file calls: non-zero to stop.
DeepcutProgressCallback = CFUNCTYPE(c_int32, POINTER(DeepcutEvent), c_void_p)


class DeepcutFlatTarget(Structure):
    _fields_ = [
        ("window", DeepcutWindow),
        ("data", c_void_p),
        ("sample_type", c_uint32),
        ("x_stride", c_ssize_t),
        ("y_stride", c_ssize_t),
        ("channel_names", POINTER(c_char_p)),
        ("channel_offsets", POINTER(c_ssize_t)),
        ("channel_count", c_size_t),
        ("keep_empty", c_uint32),
    ]


# Opaque handles are plain addresses on the Python side.
Handle = c_void_p
PHandle = POINTER(c_void_p)
Status = c_uint32
# DEEPCUT_STATUS_NULL_ARGUMENT, which a freed handle is refused with before reaching C.
STATUS_NULL_ARGUMENT = 1
# DEEPCUT_STATUS_CANCELLED, what a file call stopped by its progress callback fails with.
STATUS_CANCELLED = 10
P = POINTER

# name: (restype, argtypes), every function of include/deepcut.h (python/tests/test_header.py
# checks them against it). Every fallible function returns a DeepcutStatus.
_SIGNATURES = {
    "deepcut_version": (c_char_p, []),
    "deepcut_options_default": (Status, [P(DeepcutOptions)]),
    "deepcut_set_memory_limit": (Status, [c_uint64, P(c_uint64)]),
    "deepcut_compress": (Status, [Handle, P(DeepcutOptions), c_double, PHandle, P(DeepcutReduction)]),
    "deepcut_read_exr": (Status, [c_char_p, c_char_p, c_int64, c_uint32, P(DeepcutReport), PHandle]),
    "deepcut_write_exr": (Status, [Handle, c_char_p, c_uint32, c_uint32]),
    "deepcut_write_exr_tiled": (Status, [Handle, c_char_p, c_uint32, c_uint32, c_uint32, c_uint32]),
    "deepcut_write_flat_exr": (Status, [Handle, c_char_p, c_uint32]),
    "deepcut_flat_free": (None, [Handle]),
    "deepcut_flat_window": (Status, [Handle, P(DeepcutWindow)]),
    "deepcut_flat_channel_count": (Status, [Handle, P(c_size_t)]),
    "deepcut_flat_channel_name": (Status, [Handle, c_size_t, P(c_char_p)]),
    "deepcut_flat_read": (Status, [Handle, c_char_p, c_void_p, c_ssize_t, c_ssize_t]),
    "deepcut_flat_id_count": (Status, [Handle, P(c_size_t)]),
    "deepcut_flat_id_name": (Status, [Handle, c_size_t, P(c_char_p)]),
    "deepcut_flat_read_ids": (Status, [Handle, c_char_p, c_void_p, c_ssize_t, c_ssize_t]),
    "deepcut_image_new": (Status, [P(DeepcutImageDesc), P(DeepcutReport), PHandle]),
    "deepcut_image_free": (None, [Handle]),
    "deepcut_image_window": (Status, [Handle, P(DeepcutWindow)]),
    "deepcut_image_total_samples": (Status, [Handle, P(c_uint64)]),
    "deepcut_image_volume_model": (Status, [Handle, P(c_uint32)]),
    "deepcut_image_set_volume_model": (Status, [Handle, c_uint32]),
    "deepcut_image_sample_counts": (Status, [Handle, c_void_p, c_size_t]),
    "deepcut_image_channel_count": (Status, [Handle, P(c_size_t)]),
    "deepcut_image_channel_info": (Status, [Handle, c_size_t, P(c_char_p), P(c_uint32)]),
    "deepcut_image_read": (Status, [Handle, P(DeepcutChannel), c_size_t]),
    "deepcut_flatten": (Status, [Handle, P(DeepcutOptions), PHandle]),
    "deepcut_merge": (Status, [PHandle, c_size_t, P(DeepcutOptions), PHandle]),
    "deepcut_merge_flat": (Status, [PHandle, c_size_t, P(DeepcutOptions), PHandle]),
    "deepcut_cutout": (Status, [Handle, PHandle, c_size_t, P(DeepcutOptions), PHandle]),
    "deepcut_cutout_deep": (Status, [Handle, PHandle, c_size_t, P(DeepcutOptions), PHandle]),
    "deepcut_tidy": (Status, [Handle, P(DeepcutOptions), PHandle]),
    "deepcut_composite": (Status, [PHandle, P(c_uint32), c_size_t, P(DeepcutOptions), PHandle]),
    "deepcut_composite_deep": (Status, [PHandle, P(c_uint32), c_size_t, P(DeepcutOptions), PHandle]),
    "deepcut_composite_pixel": (
        Status,
        [PHandle, P(c_uint32), c_size_t, c_int32, c_int32, P(DeepcutOptions), P(c_char_p), c_size_t, P(c_double)],
    ),
    "deepcut_composite_deep_bounded": (
        Status,
        [PHandle, P(c_uint32), c_size_t, P(DeepcutOptions), PHandle, P(c_double)],
    ),
    "deepcut_flatten_into": (Status, [Handle, P(DeepcutOptions), P(DeepcutFlatTarget)]),
    "deepcut_merge_flat_into": (Status, [PHandle, c_size_t, P(DeepcutOptions), P(DeepcutFlatTarget)]),
    "deepcut_cutout_into": (Status, [Handle, PHandle, c_size_t, P(DeepcutOptions), P(DeepcutFlatTarget)]),
    "deepcut_composite_into": (Status, [PHandle, P(c_uint32), c_size_t, P(DeepcutOptions), P(DeepcutFlatTarget)]),
    "deepcut_composite_channels": (Status, [PHandle, P(c_uint32), c_size_t, PHandle]),
    "deepcut_cull": (Status, [Handle, P(DeepcutOptions), c_double, PHandle, P(DeepcutReduction)]),
    "deepcut_drop_transparent": (Status, [Handle, P(DeepcutOptions), c_double, PHandle, P(DeepcutReduction)]),
    "deepcut_consolidate": (
        Status,
        [Handle, P(DeepcutOptions), c_double, c_double, PHandle, P(DeepcutReduction)],
    ),
    "deepcut_compositor_new": (
        Status,
        [c_uint32, c_uint32, c_uint32, P(c_char_p), c_size_t, c_uint32, c_uint32, PHandle],
    ),
    "deepcut_compositor_add": (
        Status,
        [Handle, c_uint32, c_uint32, c_uint32, c_uint32, c_float, P(c_float), c_size_t, P(c_float), c_size_t, c_uint32],
    ),
    "deepcut_compositor_finish": (Status, [Handle, PHandle]),
    "deepcut_compositor_finish_deep": (Status, [Handle, PHandle, PHandle]),
    "deepcut_compositor_finish_deep_masked": (Status, [Handle, PHandle, PHandle]),
    "deepcut_compositor_free": (None, [Handle]),
    "deepcut_shadow_from_image": (Status, [Handle, P(DeepcutOptions), PHandle]),
    "deepcut_shadow_from_visibility": (Status, [Handle, P(DeepcutOptions), PHandle]),
    "deepcut_shadow_from_compositor": (Status, [Handle, P(DeepcutOptions), PHandle]),
    "deepcut_shadow_merge": (Status, [PHandle, c_size_t, P(DeepcutOptions), PHandle]),
    "deepcut_shadow_compress": (Status, [Handle, c_double, PHandle, P(DeepcutReduction)]),
    "deepcut_shadow_transmittance": (Status, [Handle, c_int32, c_int32, c_float, P(c_double)]),
    "deepcut_shadow_filtered": (Status, [Handle, c_double, c_double, c_float, P(c_double)]),
    "deepcut_shadow_lookup_many": (Status, [Handle, c_void_p, c_void_p, c_void_p, c_size_t, c_void_p]),
    "deepcut_shadow_image": (Status, [Handle, PHandle]),
    "deepcut_shadow_window": (Status, [Handle, P(DeepcutWindow)]),
    "deepcut_shadow_free": (None, [Handle]),
    "deepcut_select": (
        Status,
        [Handle, c_char_p, P(c_uint32), c_size_t, PHandle, c_size_t, P(DeepcutOptions), PHandle],
    ),
    "deepcut_select_deep": (
        Status,
        [Handle, c_char_p, P(c_uint32), c_size_t, PHandle, c_size_t, P(DeepcutOptions), PHandle],
    ),
    "deepcut_slice": (Status, [Handle, c_float, c_float, P(DeepcutOptions), PHandle]),
    "deepcut_crop": (Status, [Handle, P(DeepcutWindow), PHandle]),
    "deepcut_flat_crop": (Status, [Handle, P(DeepcutWindow), PHandle]),
    "deepcut_sample_counts": (Status, [Handle, PHandle]),
    "deepcut_flat_new": (Status, [P(DeepcutWindow), P(c_char_p), c_size_t, c_void_p, PHandle]),
    "deepcut_recolour": (Status, [Handle, Handle, c_uint32, P(DeepcutOptions), PHandle, P(c_uint64)]),
    "deepcut_resize": (Status, [Handle, c_uint32, c_uint32, c_uint32, P(DeepcutOptions), PHandle]),
    "deepcut_resize_with_error": (Status, [Handle, c_uint32, c_uint32, c_uint32, P(DeepcutOptions), PHandle, P(c_double)]),
    "deepcut_reader_open": (Status, [c_char_p, c_char_p, c_int64, PHandle]),
    "deepcut_reader_window": (Status, [Handle, P(DeepcutWindow)]),
    "deepcut_reader_sample_bytes": (Status, [Handle, c_int32, c_int32, P(c_uint64)]),
    "deepcut_reader_read_rows": (Status, [Handle, c_int32, c_int32, c_uint32, c_uint32, P(DeepcutReport), PHandle]),
    "deepcut_reader_free": (None, [Handle]),
    "deepcut_deep_writer_create": (
        Status,
        [c_char_p, P(DeepcutWindow), Handle, c_uint32, P(DeepcutWindow), c_int32, c_uint32, PHandle],
    ),
    "deepcut_deep_writer_write": (Status, [Handle, Handle]),
    "deepcut_deep_writer_set_state": (Status, [Handle, c_uint32]),
    "deepcut_deep_writer_finish": (Status, [Handle]),
    "deepcut_deep_writer_free": (None, [Handle]),
    "deepcut_flat_writer_create": (
        Status,
        [c_char_p, P(DeepcutWindow), Handle, c_uint32, P(DeepcutWindow), c_uint32, PHandle],
    ),
    "deepcut_flat_writer_write": (Status, [Handle, Handle]),
    "deepcut_flat_writer_finish": (Status, [Handle]),
    "deepcut_flat_writer_free": (None, [Handle]),
    "deepcut_read_flat_exr": (Status, [c_char_p, PHandle]),
    "deepcut_file_options_default": (Status, [P(DeepcutFileOptions)]),
    "deepcut_file_flatten": (
        Status,
        [c_char_p, c_char_p, P(DeepcutFileOptions), DeepcutProgressCallback, c_void_p, P(DeepcutFileSummary)],
    ),
    "deepcut_file_merge": (
        Status,
        [P(c_char_p), c_size_t, c_char_p, c_char_p, P(DeepcutFileOptions), DeepcutProgressCallback, c_void_p, P(DeepcutFileSummary)],
    ),
    "deepcut_file_cutout": (
        Status,
        [c_char_p, P(c_char_p), c_size_t, c_char_p, c_char_p, P(DeepcutFileOptions), DeepcutProgressCallback, c_void_p, P(DeepcutFileSummary)],
    ),
    "deepcut_file_tidy": (
        Status,
        [c_char_p, c_char_p, P(DeepcutFileOptions), DeepcutProgressCallback, c_void_p, P(DeepcutFileSummary)],
    ),
    "deepcut_file_compress": (
        Status,
        [c_char_p, c_double, c_char_p, P(DeepcutFileOptions), DeepcutProgressCallback, c_void_p, P(DeepcutFileSummary)],
    ),
    "deepcut_file_reduce": (
        Status,
        [c_char_p, P(DeepcutReduceSteps), c_char_p, P(DeepcutFileOptions), DeepcutProgressCallback, c_void_p, P(DeepcutFileSummary)],
    ),
    "deepcut_file_select": (
        Status,
        [
            c_char_p, P(c_uint32), c_size_t, P(c_char_p), c_size_t, c_char_p, P(c_char_p), c_size_t, c_char_p, c_char_p,
            P(DeepcutFileOptions), DeepcutProgressCallback, c_void_p, P(DeepcutFileSummary),
        ],
    ),
    "deepcut_file_slice": (
        Status,
        [c_char_p, c_float, c_float, c_char_p, c_char_p, P(DeepcutFileOptions), DeepcutProgressCallback, c_void_p, P(DeepcutFileSummary)],
    ),
    "deepcut_file_recolour": (
        Status,
        [c_char_p, c_char_p, c_uint32, c_char_p, P(DeepcutFileOptions), DeepcutProgressCallback, c_void_p, P(DeepcutFileSummary)],
    ),
    "deepcut_file_resize": (
        Status,
        [
            c_char_p, c_uint32, c_uint32, c_double, c_uint32, c_double, c_char_p,
            P(DeepcutFileOptions), DeepcutProgressCallback, c_void_p, P(DeepcutFileSummary),
        ],
    ),
    "deepcut_file_crop": (
        Status,
        [c_char_p, DeepcutWindow, c_char_p, P(DeepcutFileOptions), DeepcutProgressCallback, c_void_p, P(DeepcutFileSummary)],
    ),
    "deepcut_file_counts": (
        Status,
        [c_char_p, c_char_p, P(DeepcutFileOptions), DeepcutProgressCallback, c_void_p, P(DeepcutFileSummary)],
    ),
    "deepcut_file_shadow": (
        Status,
        [P(c_char_p), c_size_t, c_double, c_char_p, P(DeepcutFileOptions), DeepcutProgressCallback, c_void_p, P(DeepcutFileSummary)],
    ),
    "deepcut_deepen_default": (Status, [P(DeepcutDeepen)]),
    "deepcut_deepen": (Status, [Handle, P(DeepcutDeepen), PHandle]),
    "deepcut_file_deepen": (
        Status,
        [c_char_p, P(DeepcutDeepen), c_char_p, P(DeepcutFileOptions), DeepcutProgressCallback, c_void_p, P(DeepcutFileSummary)],
    ),
    "deepcut_translate": (Status, [Handle, c_int32, c_int32, PHandle]),
    "deepcut_translate_filtered": (Status, [Handle, c_double, c_double, c_uint32, P(DeepcutOptions), PHandle]),
    "deepcut_depth_transform": (Status, [Handle, c_double, c_double, PHandle]),
    "deepcut_file_translate": (
        Status,
        [
            c_char_p, c_double, c_double, c_uint32, c_char_p,
            P(DeepcutFileOptions), DeepcutProgressCallback, c_void_p, P(DeepcutFileSummary),
        ],
    ),
    "deepcut_file_depth_transform": (
        Status,
        [c_char_p, c_double, c_double, c_char_p, P(DeepcutFileOptions), DeepcutProgressCallback, c_void_p, P(DeepcutFileSummary)],
    ),
    "deepcut_grade_default": (Status, [P(DeepcutGrade)]),
    "deepcut_grade": (Status, [Handle, P(DeepcutGrade), Handle, c_char_p, P(DeepcutOptions), PHandle]),
    "deepcut_file_grade": (
        Status,
        [
            c_char_p, P(DeepcutGrade), c_char_p, c_char_p, c_char_p,
            P(DeepcutFileOptions), DeepcutProgressCallback, c_void_p, P(DeepcutFileSummary),
        ],
    ),
    "deepcut_keymix": (Status, [Handle, Handle, Handle, c_char_p, PHandle]),
    "deepcut_file_keymix": (
        Status,
        [
            c_char_p, c_char_p, c_char_p, c_char_p, c_char_p,
            P(DeepcutFileOptions), DeepcutProgressCallback, c_void_p, P(DeepcutFileSummary),
        ],
    ),
    "deepcut_camera_read": (Status, [c_char_p, c_char_p, c_int64, P(DeepcutCamera)]),
    "deepcut_points": (Status, [Handle, P(DeepcutCamera), PHandle]),
    "deepcut_points_free": (None, [Handle]),
    "deepcut_points_count": (Status, [Handle, P(c_size_t)]),
    "deepcut_points_read": (Status, [Handle, c_void_p, c_void_p, c_void_p]),
    "deepcut_points_id_count": (Status, [Handle, P(c_size_t)]),
    "deepcut_points_id_name": (Status, [Handle, c_size_t, P(c_char_p)]),
    "deepcut_points_read_ids": (Status, [Handle, c_char_p, c_void_p]),
    "deepcut_points_write_ply": (Status, [Handle, c_char_p]),
    "deepcut_file_points": (
        Status,
        [c_char_p, P(DeepcutCamera), c_char_p, P(DeepcutFileOptions), DeepcutProgressCallback, c_void_p, P(DeepcutFileSummary)],
    ),
    "deepcut_manifest_read": (Status, [c_char_p, c_char_p, c_int64, PHandle]),
    "deepcut_manifest_free": (None, [Handle]),
    "deepcut_manifest_group_count": (Status, [Handle, P(c_size_t)]),
    "deepcut_manifest_group": (Status, [Handle, c_size_t, P(DeepcutManifestGroup)]),
    "deepcut_manifest_entry": (Status, [Handle, c_size_t, c_size_t, P(c_uint64), P(c_char_p)]),
    "deepcut_manifest_lookup": (Status, [Handle, c_char_p, c_char_p, P(c_uint64), c_size_t, P(c_size_t)]),
    "deepcut_last_error": (c_char_p, []),
    "deepcut_status_name": (c_char_p, [c_uint32]),
}


def _library_name() -> str:
    if sys.platform == "darwin":
        return "libdeepcut.dylib"
    if os.name == "nt":
        return "deepcut.dll"
    return "libdeepcut.so"


def _find_library() -> Path:
    override = os.environ.get("DEEPCUT_LIBRARY")
    if override:
        return Path(override)
    here = Path(__file__).resolve().parent / _library_name()
    if here.exists():
        return here
    raise ImportError(
        f"deepcut: {_library_name()} is not installed beside {Path(__file__).parent}; "
        "install the package with `pip install ./python` from a deepcut checkout, "
        "or point DEEPCUT_LIBRARY at a built library"
    )


def _load() -> tuple[ctypes.CDLL, Path]:
    path = _find_library()
    try:
        handle = ctypes.CDLL(str(path))
    except OSError as e:
        raise ImportError(f"deepcut: cannot load {path}: {e}") from e
    for name, (restype, argtypes) in _SIGNATURES.items():
        try:
            fn = getattr(handle, name)
        except AttributeError as e:
            raise ImportError(f"deepcut: {path} has no {name}: it is older than this package") from e
        fn.restype = restype
        fn.argtypes = argtypes
    return handle, path


lib, library_path = _load()


class Error(Exception):
    """A call deepcut refused: ``status`` is the ``DeepcutStatus`` value, ``status_name`` its
    C name (such as ``"DEEPCUT_STATUS_INVALID_VALUE"``), ``message`` deepcut's explanation."""

    def __init__(self, status: int, message: str, status_name: Optional[str] = None) -> None:
        self.status = int(status)
        self.message = message
        self.status_name = status_name or lib.deepcut_status_name(self.status).decode()
        super().__init__(f"{self.status_name}: {message}")


def check(status: int) -> None:
    """Raises :class:`Error` for a non-zero status, with this thread's last-error message."""
    if status != 0:
        message = lib.deepcut_last_error()
        raise Error(status, message.decode("utf-8", "replace") if message else "")
