"""deepcut: exact compositing of deep images, from Python.

A thin layer over deepcut's C ABI (``libdeepcut``, loaded with ctypes): every operation runs
in the library, with the GIL released during the call. NumPy arrays go in and come out, and
flat results go straight into the caller's own arrays (:mod:`deepcut.flat_into`);
OpenImageIO is optional (:mod:`deepcut.oiio`).

>>> import deepcut, numpy as np
>>> counts = np.array([[2]], dtype=np.uint32)
>>> img = deepcut.Image(counts, {"Z": np.float32([1, 2]), "A": np.float32([.5, .5]),
...                              "R": np.float32([.5, .5])})
>>> float(deepcut.flatten(img).channel("A")[0, 0])
0.75
"""

from ._capi import Error, library_path
from .images import (
    COINCIDENCES,
    COMPRESSIONS,
    DEPTHS,
    FLAGS_CHANNEL,
    MASK_CHANNELS,
    MODELS,
    PARTS,
    SAMPLE_FLAGS,
    VALUE_POLICIES,
    Flat,
    Image,
    Options,
    Reduction,
    Report,
    Window,
    composite,
    composite_deep,
    composite_pixel,
    compress,
    consolidate,
    crop,
    cull,
    cutout,
    cutout_deep,
    drop_transparent,
    flat_image,
    flatten,
    merge,
    merge_flat,
    read,
    read_flat,
    recolour,
    resize,
    resize_with_error,
    sample_counts,
    select,
    set_memory_limit,
    slice,
    tidy,
    version,
    write,
)
from .flat_into import composite_channels, composite_into, cutout_into, flatten_into, merge_flat_into
from .pointcloud import Camera, Points, points, read_camera
from .render import Compositor, ShadowMap, merge_shadow_maps, shadow_map
from .transforms import DEPTH_FROM, deepen, depth_transform, grade, keymix, translate
from .stream import DeepWriter, FlatWriter, Reader
from .manifest import Manifest, ManifestEntry, ManifestGroup
from . import files

__version__ = version()

__all__ = [
    "COINCIDENCES",
    "COMPRESSIONS",
    "DEPTHS",
    "DEPTH_FROM",
    "FLAGS_CHANNEL",
    "MASK_CHANNELS",
    "MODELS",
    "PARTS",
    "SAMPLE_FLAGS",
    "VALUE_POLICIES",
    "Camera",
    "Compositor",
    "DeepWriter",
    "Error",
    "Flat",
    "FlatWriter",
    "Image",
    "Manifest",
    "ManifestEntry",
    "ManifestGroup",
    "Options",
    "Points",
    "Reader",
    "Reduction",
    "Report",
    "ShadowMap",
    "Window",
    "composite",
    "composite_channels",
    "composite_deep",
    "composite_into",
    "composite_pixel",
    "compress",
    "consolidate",
    "crop",
    "cull",
    "cutout",
    "cutout_deep",
    "cutout_into",
    "deepen",
    "depth_transform",
    "drop_transparent",
    "files",
    "flat_image",
    "flatten",
    "flatten_into",
    "grade",
    "keymix",
    "library_path",
    "merge",
    "merge_flat",
    "merge_flat_into",
    "merge_shadow_maps",
    "points",
    "read",
    "read_camera",
    "read_flat",
    "recolour",
    "resize",
    "resize_with_error",
    "sample_counts",
    "select",
    "set_memory_limit",
    "shadow_map",
    "slice",
    "tidy",
    "translate",
    "version",
    "write",
]
