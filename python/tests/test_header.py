"""The package's copies of include/deepcut.h against the header itself: every C function in
``_capi``'s table with its parameters' types, every struct field for field, and every enum
value the package passes equal to the header's. A function or value added to the C ABI fails
here until the package declares it."""

import ctypes
import re
from pathlib import Path

import pytest

import deepcut
from deepcut import _capi, files, images, transforms

ROOT = Path(__file__).resolve().parents[2]
HEADER = ROOT / "include" / "deepcut.h"


def _source() -> str:
    text = HEADER.read_text()
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    return re.sub(r"//[^\n]*", " ", text)


SOURCE = _source()

# Every enum and its values: `typedef enum DeepcutStatus {...}`, `enum DeepcutModel : uint32_t {...}`.
ENUMS = {
    name: {k: int(v) for k, v in re.findall(r"\b(\w+)\s*=\s*(\d+)\s*,", body)}
    for name, body in re.findall(r"\benum\s+(\w+)[^{;]*\{([^}]*)\}", SOURCE)
}


def _typed(declaration: str):
    """``const char *name`` as ("const char *", "name"); an array ``T name[3]`` as ("T [3]", "name")."""
    c_type, name, size = re.fullmatch(r"(.*?)(\w+)\s*(\[\d+\])?", " ".join(declaration.split())).groups()
    return (c_type.strip() + (f" {size}" if size else "")), name


# Structs with fields, as (type, name) pairs; and the opaque ones, known only by name.
STRUCTS = {
    name: [_typed(f) for f in body.split(";") if f.strip()]
    for name, body in re.findall(r"typedef struct (\w+) \{([^}]*)\} \1;", SOURCE)
}
OPAQUE = set(re.findall(r"typedef struct (\w+) \1;", SOURCE))
# Function pointer types: `typedef int32_t (*Name)(const struct DeepcutEvent *event, void *user_data);`
CALLBACKS = {
    name: (" ".join(ret.split()), [_typed(p)[0] for p in params.split(",")])
    for ret, name, params in re.findall(r"typedef ([\w \*]+?)\s*\(\*(\w+)\)\(([^)]*)\);", SOURCE)
}
DEFINES = dict(re.findall(r"#define (\w+)[ \t]+([^\n]+)", SOURCE))


DECLARATIONS = SOURCE[SOURCE.index('extern "C" {') :]


def _declarations():
    out = {}
    for ret, name, params in re.findall(r"([\w \*]+?)\s*\b(deepcut_\w+)\s*\(([^)]*)\)\s*;", DECLARATIONS):
        params = " ".join(params.split())
        types = [] if params == "void" else [_typed(p)[0] for p in params.split(",")]
        out[name] = (" ".join(ret.split()), types)
    return out


FUNCTIONS = _declarations()

SCALARS = {
    "uint32_t": ctypes.c_uint32,
    "int32_t": ctypes.c_int32,
    "uint64_t": ctypes.c_uint64,
    "int64_t": ctypes.c_int64,
    "size_t": ctypes.c_size_t,
    "ptrdiff_t": ctypes.c_ssize_t,
    "double": ctypes.c_double,
    "float": ctypes.c_float,
}


def _split(c_type: str):
    """``const struct DeepcutImage *const *`` as ("DeepcutImage", 2)."""
    words = [w for w in c_type.replace("*", " * ").split() if w not in ("const", "struct", "enum")]
    return words[0], words.count("*")


def _accepts(c_type: str, py_type) -> bool:
    """Whether ``py_type`` (a ctypes type, or None for void) passes a C ``c_type`` as C reads it."""
    array = re.fullmatch(r"(.*) \[(\d+)\]", c_type)
    if array:  # a fixed array field: that many of the element
        element, length = array.groups()
        return (
            isinstance(py_type, type)
            and issubclass(py_type, ctypes.Array)
            and py_type._length_ == int(length)
            and _accepts(element, py_type._type_)
        )
    base, depth = _split(c_type)
    if depth == 0:
        if base == "void":
            return py_type is None
        if base in CALLBACKS:  # the package's CFUNCTYPE of that name, taking what C passes
            ret, params = CALLBACKS[base]
            ours = getattr(_capi, base, None)
            return (
                py_type is ours
                and _accepts(ret, ours._restype_)
                and len(ours._argtypes_) == len(params)
                and all(_accepts(c, p) for c, p in zip(params, ours._argtypes_))
            )
        if base in ENUMS:  # fixed to uint32_t (cbindgen), DeepcutStatus the size of an int
            return py_type is ctypes.c_uint32
        if base in STRUCTS:
            return py_type is getattr(_capi, base, None)
        return py_type is SCALARS[base]
    if base == "char":
        return py_type is (ctypes.c_char_p if depth == 1 else ctypes.POINTER(ctypes.c_char_p))
    if base in OPAQUE:  # a handle is an address: the handle itself, or where handles are
        return py_type is (ctypes.c_void_p if depth == 1 else ctypes.POINTER(ctypes.c_void_p))
    if base in STRUCTS:
        return depth == 1 and py_type is ctypes.POINTER(getattr(_capi, base, None))
    # numbers or bytes: a typed pointer to the element, or a plain address
    element = None if base == "void" else SCALARS[base]
    return py_type is ctypes.c_void_p or (depth == 1 and element is not None and py_type is ctypes.POINTER(element))


def test_the_header_was_read():
    # The patterns above found something of each kind (a test that checked nothing would
    # pass), and every function: one they cannot read fails here rather than going unchecked.
    assert len(FUNCTIONS) == len(re.findall(r"\bdeepcut_\w+\s*\(", DECLARATIONS)) > 50
    assert FUNCTIONS["deepcut_write_exr"] == (
        "enum DeepcutStatus",
        ["const struct DeepcutImage *", "const char *", "uint32_t", "uint32_t"],
    )
    assert ENUMS["DeepcutStatus"]["DEEPCUT_STATUS_OK"] == 0 and "DeepcutFilter" in ENUMS
    assert ("int32_t", "x_max") in STRUCTS["DeepcutWindow"] and "DeepcutImage" in OPAQUE
    assert ("const char *", "name") in STRUCTS["DeepcutChannel"]
    assert DEFINES["DEEPCUT_VERSION_STRING"].startswith('"')
    assert ("struct DeepcutReduction [3]", "steps") in STRUCTS["DeepcutFileSummary"]
    assert CALLBACKS["DeepcutProgressCallback"] == ("int32_t", ["const struct DeepcutEvent *", "void *"])


def test_every_c_function_is_declared_and_nothing_else():
    assert sorted(set(FUNCTIONS) - set(_capi._SIGNATURES)) == []
    assert sorted(set(_capi._SIGNATURES) - set(FUNCTIONS)) == []


@pytest.mark.parametrize("name", sorted(FUNCTIONS))
def test_every_c_function_has_the_headers_signature(name):
    ret, params = FUNCTIONS[name]
    assert name in _capi._SIGNATURES, f"_capi does not declare {name}"
    restype, argtypes = _capi._SIGNATURES[name]
    assert _accepts(ret, restype), f"{name} returns {ret}, declared {restype}"
    assert len(argtypes) == len(params), f"{name} takes {len(params)} arguments, declared {len(argtypes)}"
    for i, (c_type, py_type) in enumerate(zip(params, argtypes)):
        assert _accepts(c_type, py_type), f"{name} argument {i} is {c_type}, declared {py_type}"


@pytest.mark.parametrize("name", sorted(STRUCTS))
def test_every_struct_is_laid_out_as_in_the_header(name):
    cls = getattr(_capi, name)
    assert [f[0] for f in cls._fields_] == [n for _, n in STRUCTS[name]]
    for (field, py_type), (c_type, _) in zip(cls._fields_, STRUCTS[name]):
        assert _accepts(c_type, py_type) or (
            # a field holding a pointer to numbers or pointers is a plain address
            _split(c_type)[1] > 0 and py_type is ctypes.c_void_p
        ), f"{name}.{field} is {c_type}, declared {py_type}"


# Where the package holds each C enum: a table of lower-case names ('-' for '_') to values.
# Those under PARTIAL list only what the package passes.
TABLES = {
    "DeepcutModel": ("DEEPCUT_MODEL_", {**images.MODELS, "none": images._NO_MODEL}),
    "DeepcutCoincidence": ("DEEPCUT_COINCIDENCE_", images.COINCIDENCES),
    "DeepcutDepth": ("DEEPCUT_DEPTH_", images.DEPTHS),
    "DeepcutValuePolicy": ("DEEPCUT_VALUES_", images.VALUE_POLICIES),
    "DeepcutSampleType": (
        "DEEPCUT_TYPE_",
        {"uint": images._TYPE_UINT, "half": images._TYPE_HALF, "float": images._TYPE_FLOAT},
    ),
    "DeepcutLayout": ("DEEPCUT_LAYOUT_", {"contiguous": images._LAYOUT_CONTIGUOUS}),
    "DeepcutPart": ("DEEPCUT_PART_", images.PARTS),
    "DeepcutCompression": ("DEEPCUT_COMPRESSION_", images.COMPRESSIONS),
    "DeepcutFilter": ("DEEPCUT_FILTER_", images.FILTERS),
    "DeepcutStatus": (
        "DEEPCUT_STATUS_",
        {"null_argument": _capi.STATUS_NULL_ARGUMENT, "cancelled": _capi.STATUS_CANCELLED},
    ),
    "DeepcutFileLayout": ("DEEPCUT_FILE_LAYOUT_", files.LAYOUTS),
    "DeepcutFlatType": ("DEEPCUT_FLAT_TYPE_", files.FLAT_TYPES),
    "DeepcutEventKind": ("DEEPCUT_EVENT_", files.EVENT_KINDS),
    "DeepcutDepthFrom": ("DEEPCUT_DEPTH_FROM_", transforms.DEPTH_FROM),
    "DeepcutSubpixel": ("DEEPCUT_SUBPIXEL_", images.SUBPIXEL),
    "DeepcutSampleFlag": ("DEEPCUT_SAMPLE_", images.SAMPLE_FLAGS),
}
PARTIAL = {
    "DeepcutLayout",  # NumPy arrays are passed contiguous, never as per-pixel pointers
    "DeepcutStatus",  # errors take their names from deepcut_status_name
}


def test_every_c_enum_has_a_place_in_the_package():
    assert sorted(ENUMS) == sorted(TABLES)


@pytest.mark.parametrize("enum", sorted(TABLES))
def test_every_enum_value_is_the_headers(enum):
    prefix, table = TABLES[enum]
    c_values = ENUMS[enum]
    ours = {prefix + key.upper().replace("-", "_"): value for key, value in table.items()}
    assert {k: c_values.get(k) for k in ours} == ours
    if enum not in PARTIAL:
        assert sorted(c_values) == sorted(ours), f"the package lacks some of {enum}"


def test_status_names_are_the_headers():
    for name, value in ENUMS["DeepcutStatus"].items():
        assert _capi.lib.deepcut_status_name(value).decode() == name
        assert _capi.Error(value, "").status_name == name


def test_the_version_is_the_headers():
    version = DEFINES["DEEPCUT_VERSION_STRING"].strip('"')
    assert deepcut.version() == version == deepcut.__version__
    pyproject = (ROOT / "python" / "pyproject.toml").read_text()
    assert re.search(r'^version = "([^"]+)"', pyproject, flags=re.M).group(1) == version
    parts = [DEFINES[f"DEEPCUT_VERSION_{p}"] for p in ("MAJOR", "MINOR", "PATCH")]
    assert ".".join(parts) == version
