"""The Python API on hand-derived cases.

Tolerances: results are f32. Where the exact answer is a short dyadic fraction (all of these
cases) the f64 engine is within a few 2^-53 of it and rounding to f32 gives it back or a
neighbour, so the bound is one f32 ulp at the value (`ulp`). Cases through log/exp say so.
"""

import ctypes
import struct
import threading
import time
import tracemalloc

import numpy as np
import pytest

import deepcut
from deepcut import _capi


def ulp(v):
    return float(np.spacing(np.float32(abs(v))))


def assert_close(got, want):
    assert abs(float(got) - want) <= ulp(want), (float(got), want)


def one_pixel(samples, channels=("Z", "A", "R", "G", "B"), **kw):
    """An image of one pixel from rows of sample values."""
    rows = np.array(samples, dtype=np.float32).reshape(len(samples), len(channels))
    return deepcut.Image(np.array([[len(samples)]]), {c: rows[:, i] for i, c in enumerate(channels)}, **kw)


def pixel(flat, *names):
    return tuple(float(flat.channel(n)[0, 0]) for n in names)


# -- the seed's three-layer case (§3.3): holdout .5 in front of surfaces .5 (red) and .5 (green)
# Behind the holdout 1/2 of the light is left; red shows 1/2·.5 = .25 of itself, green
# 1/2·1/2·.5 = .125; alpha is what the two surfaces cover: .25 + .125 = .375.
SEED_HOLDOUT_FIRST = {"R": 0.25, "G": 0.125, "B": 0.0, "A": 0.375}
# Surface, holdout, surface: red .5 over everything (.5), green behind both: .5·.5·.5 = .125;
# alpha .5 + .125 = .625.
SEED_SURFACE_FIRST = {"R": 0.5, "G": 0.125, "B": 0.0, "A": 0.625}


@pytest.mark.parametrize("unsorted", [False, True])
def test_seed_three_layer_case_through_the_compositor(unsorted):
    frags = [(1.0, (0, 0, 0), True), (2.0, (0.5, 0, 0), False), (3.0, (0, 0.5, 0), False)]
    with deepcut.Compositor(1, 1, colours=("R", "G", "B"), unsorted=unsorted) as comp:
        for z, colour, cut in reversed(frags) if unsorted else frags:
            comp.add(0, 0, z, colour, 0.5, cutout=cut)
        flat = comp.finish()
    for ch, want in SEED_HOLDOUT_FIRST.items():
        assert_close(flat.channel(ch)[0, 0], want)


def test_seed_three_layer_case_surface_first_through_the_compositor():
    with deepcut.Compositor(1, 1, colours=("R", "G", "B")) as comp:
        comp.add(0, 0, 1.0, (0.5, 0, 0), 0.5)
        comp.add(0, 0, 2.0, (0, 0, 0), 0.5, cutout=True)
        comp.add(0, 0, 3.0, (0, 0.5, 0), 0.5)
        flat = comp.finish()
    for ch, want in SEED_SURFACE_FIRST.items():
        assert_close(flat.channel(ch)[0, 0], want)


def test_seed_three_layer_case_as_deep_images_and_recorded_fragments():
    holdout = one_pixel([[1, 0.5, 0, 0, 0]])
    surfaces = one_pixel([[2, 0.5, 0.5, 0, 0], [3, 0.5, 0, 0.5, 0]])
    got = deepcut.composite([holdout, surfaces], ["holdout", "element"])
    cut = deepcut.cutout(surfaces, [holdout])
    deep = deepcut.cutout_deep(surfaces, [holdout])
    for ch, want in SEED_HOLDOUT_FIRST.items():
        assert_close(got.channel(ch)[0, 0], want)
        assert_close(cut.channel(ch)[0, 0], want)
        # the deep cutout stores f32 samples, flattened again: two roundings, two ulps
        assert abs(deepcut.flatten(deep).channel(ch)[0, 0] - want) <= 2 * ulp(want)
    # the compositor's recorded fragments, cut out again, say the same
    with deepcut.Compositor(1, 1, colours=("R", "G", "B"), record=True) as comp:
        comp.add(0, 0, 1.0, (0, 0, 0), 0.5, cutout=True)
        comp.add(0, 0, 2.0, (0.5, 0, 0), 0.5)
        comp.add(0, 0, 3.0, (0, 0.5, 0), 0.5)
        elements, holdouts = comp.finish_deep()
    again = deepcut.cutout(elements, [holdouts])
    for ch, want in SEED_HOLDOUT_FIRST.items():
        assert_close(again.channel(ch)[0, 0], want)


def test_double_precision_pixel():
    holdout = one_pixel([[1, 0.5, 0, 0, 0]])
    surfaces = one_pixel([[2, 0.5, 0.5, 0, 0], [3, 0.5, 0, 0.5, 0]])
    got = deepcut.composite_pixel([holdout, surfaces], ["holdout", "element"], 0, 0, ["R", "G", "A"])
    # dyadic answers, tens of f64 operations: exact to a few 2^-53
    for ch in ("R", "G", "A"):
        assert abs(got[ch] - SEED_HOLDOUT_FIRST[ch]) <= 8 * 2.0**-53


# -- options by keyword, with the C names


def test_model_keyword_changes_a_volume_cut_in_half():
    # A volume [1, 3) of alpha .75 cut by an opaque holdout point at 2 (its middle).
    # linear: alpha rises linearly, half the thickness gives .75/2 = .375, colour the same.
    # exponential: 1 - (1 - .75)^(1/2) = .5, colour in proportion: .75 · .5/.75 = .5.
    # (through log1p/expm1 in f64: within 1e-15 of these, so one f32 ulp still holds)
    volume = one_pixel([[1, 3, 0.75, 0.75]], channels=("Z", "ZBack", "A", "R"))
    wall = one_pixel([[2, 2, 1, 0]], channels=("Z", "ZBack", "A", "R"))
    for model, want in (("linear", 0.375), ("exponential", 0.5)):
        flat = deepcut.cutout(volume, [wall], model=model)
        assert_close(flat.channel("A")[0, 0], want)
        assert_close(flat.channel("R")[0, 0], want)
    opts = deepcut.Options(model="linear")
    assert_close(deepcut.cutout(volume, [wall], opts).channel("A")[0, 0], 0.375)
    assert_close(deepcut.cutout(volume, [wall], opts, model=0).channel("A")[0, 0], 0.5)


def test_coincidence_keyword():
    # Two points at the same depth, red .5 then green .5 (input order). ordered: red over
    # green, R .5 G .25; symmetric (exponential): each takes half of the joint .75, R = G = .375.
    red = one_pixel([[1, 0.5, 0.5, 0, 0]])
    green = one_pixel([[1, 0.5, 0, 0.5, 0]])
    ordered = deepcut.merge_flat([red, green], coincidence="ordered")
    assert_close(ordered.channel("R")[0, 0], 0.5)
    assert_close(ordered.channel("G")[0, 0], 0.25)
    symmetric = deepcut.merge_flat([red, green])
    assert_close(symmetric.channel("A")[0, 0], 0.75)
    assert_close(symmetric.channel("R")[0, 0], symmetric.channel("G")[0, 0])


def test_bad_options_are_refused():
    img = one_pixel([[1, 0.5, 0.5, 0, 0]])
    with pytest.raises(TypeError, match="unknown option"):
        deepcut.flatten(img, modle="linear")
    with pytest.raises(ValueError, match="unknown model 'cubic'"):
        deepcut.flatten(img, model="cubic")
    with pytest.raises(deepcut.Error) as e:
        deepcut.flatten(img, model=7)
    assert e.value.status == 2 and e.value.status_name == "DEEPCUT_STATUS_INVALID_ARGUMENT"
    assert "model" in e.value.message


# -- bad input: a clear error, never a crash


def test_bad_input_raises_with_deepcuts_message():
    with pytest.raises(deepcut.Error) as e:
        one_pixel([[0.5, 0.5]], channels=("A", "R"))  # no Z
    assert e.value.status == 2 and "Z" in e.value.message
    assert str(e.value).startswith("DEEPCUT_STATUS_INVALID_ARGUMENT: ")
    with pytest.raises(deepcut.Error) as e:
        one_pixel([[1, 1.5, 0, 0, 0]])  # alpha above 1
    assert e.value.status == 3 and "alpha" in e.value.message


def test_shapes_that_would_read_past_a_buffer_are_refused_before_the_call():
    counts = np.array([[3]])
    with pytest.raises(ValueError, match="has 2 values but the counts sum to 3"):
        deepcut.Image(counts, {"Z": np.float32([1, 2]), "A": np.float32([0.5, 0.5])})
    with pytest.raises(ValueError, match="2-D"):
        deepcut.Image(np.array([3]), {"Z": np.float32([1, 2, 3])})
    with pytest.raises(ValueError, match="window"):
        deepcut.Image(counts, {"Z": np.float32([1, 2, 3]), "A": np.float32([0.5] * 3)}, window=(0, 0, 1, 0))
    with pytest.raises(ValueError, match=r"\[0, 2\^32\)"):
        deepcut.Image(np.array([[-1]]), {"Z": np.float32([])})
    with pytest.raises(TypeError, match="dtype"):
        deepcut.Image(np.array([[1]]), {"Z": np.array(["x"]), "A": np.float32([1])})
    with pytest.raises(ValueError, match="parts"):
        deepcut.composite([one_pixel([[1, 0.5, 0, 0, 0]])], ["element", "holdout"])


def test_integer_channels_are_kept_whole():
    # 2^24 + 1 is not a float32: an id channel given as int64 must not be rounded to one
    ids = np.array([2**24 + 1, 3], dtype=np.int64)
    img = deepcut.Image(np.array([[2]]), {"Z": np.float32([1, 2]), "A": np.float32([0.5, 0.5]), "id": ids})
    assert img.channel_types["id"] == np.uint32
    np.testing.assert_array_equal(img.channel("id"), ids)
    with pytest.raises(ValueError, match="2\\^32"):
        deepcut.Image(np.array([[1]]), {"Z": np.float32([1]), "A": np.float32([1]), "id": np.int64([-1])})


def test_file_errors(tmp_path):
    with pytest.raises(deepcut.Error) as e:
        deepcut.read(tmp_path / "missing.exr")
    assert e.value.status == 7 and "missing.exr" in e.value.message
    junk = tmp_path / "junk.exr"
    junk.write_bytes(b"not an exr file at all")
    with pytest.raises(deepcut.Error) as e:
        deepcut.read(junk)
    assert e.value.status == 8


def test_nan_refused_or_repaired_and_counted():
    with pytest.raises(deepcut.Error) as e:
        one_pixel([[1, 0.5, np.nan, 0, 0]])
    assert e.value.status_name == "DEEPCUT_STATUS_INVALID_VALUE" and "NaN" in e.value.message
    with pytest.raises(deepcut.Error) as e:
        one_pixel([[np.nan, 0.5, 0, 0, 0]])
    assert e.value.status == 3
    repaired = one_pixel([[1, 0.5, np.nan, 0, 0]], value_policy="sanitise")
    assert repaired.report.colour_nan_zeroed == 1
    assert repaired.channel("R")[0] == 0
    shadow = deepcut.shadow_map(one_pixel([[1, 0.5, 0, 0, 0]]))
    with pytest.raises(deepcut.Error) as e:
        shadow.transmittance(0, 0, float("nan"))
    assert e.value.status == 3


def test_freed_and_foreign_objects_are_refused():
    img = one_pixel([[1, 0.5, 0.5, 0, 0]])
    flat = deepcut.flatten(img)
    with pytest.raises(TypeError, match="must be a deepcut.Image, not Flat"):
        deepcut.flatten(flat)
    with pytest.raises(TypeError, match="not int"):
        deepcut.merge([img, 12345])
    with pytest.raises(TypeError, match="sequence"):
        deepcut.merge(img)
    with pytest.raises(TypeError):
        deepcut.write(object(), "x.exr")
    img.free()
    img.free()  # twice is harmless
    for call in (lambda: deepcut.flatten(img), lambda: img.total_samples, lambda: deepcut.merge([img])):
        with pytest.raises(deepcut.Error) as e:
            call()
        assert e.value.status_name == "DEEPCUT_STATUS_NULL_ARGUMENT" and "freed" in e.value.message
    with flat:
        pass
    with pytest.raises(deepcut.Error, match="freed"):
        flat.channel("R")


# -- NumPy in and out without copies


def _large(n):
    rng = np.random.default_rng(1)
    counts = np.full((n // 4, 4), 1, dtype=np.uint32)
    z = rng.random(n, dtype=np.float32) + 1
    a = rng.random(n, dtype=np.float32)
    return counts, {"Z": z, "A": a, "R": a * 0.5}


def test_no_copy_of_float32_inputs():
    # tracemalloc sees NumPy's allocations (NumPy reports them to it), not deepcut's own
    # (Rust's allocator). A copy of one channel would be 4 * n bytes; the measurement must
    # show far less for float32 inputs and at least that for float64 ones (which are
    # converted: the control that shows the measurement sees copies).
    n = 4_000_000
    counts, channels = _large(n)
    tracemalloc.start()
    try:
        img = deepcut.Image(counts, channels)
        _, peak32 = tracemalloc.get_traced_memory()
        tracemalloc.reset_peak()
        wide = {k: v.astype(np.float64) for k, v in channels.items()}
        tracemalloc.reset_peak()
        base = tracemalloc.get_traced_memory()[0]
        img64 = deepcut.Image(counts, wide)
        peak64 = tracemalloc.get_traced_memory()[1] - base
    finally:
        tracemalloc.stop()
    assert peak32 < n // 16, peak32
    assert peak64 >= 4 * n, peak64
    assert img.total_samples == img64.total_samples == n
    np.testing.assert_array_equal(img.channel("Z"), channels["Z"])  # same bits back


def test_strided_views_are_read_in_place():
    # Interleaved samples (one record per sample, as DeepData holds them): each channel a view
    # with a 12-byte stride, no copy; the values come back as they were.
    n = 1_000_000
    rec = np.random.default_rng(2).random((n, 3), dtype=np.float32)
    rec[:, 0] += 1
    views = {"Z": rec[:, 0], "A": rec[:, 1], "R": rec[:, 2]}
    assert not views["Z"].flags.c_contiguous
    counts = np.ones((n, 1), dtype=np.uint32)
    tracemalloc.start()
    try:
        img = deepcut.Image(counts, views)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < n // 4, peak
    np.testing.assert_array_equal(img.channel("R"), rec[:, 2])


def test_outputs_are_written_in_place():
    counts, channels = _large(400_000)
    img = deepcut.Image(counts, channels)
    out = np.empty(img.total_samples, dtype=np.float32)
    got = img.channel("A", out=out)
    assert got is out
    np.testing.assert_array_equal(out, channels["A"])
    flat = deepcut.flatten(img)
    plane = np.zeros((flat.shape[1], flat.shape[0]), dtype=np.float32).T  # column-major view
    assert flat.channel("A", out=plane) is plane
    # one point per pixel flattens to itself
    np.testing.assert_array_equal(plane.reshape(-1), channels["A"])
    half = img.channel("A", dtype=np.float16)
    np.testing.assert_array_equal(half, channels["A"].astype(np.float16))
    with pytest.raises(ValueError, match="out must be"):
        img.channel("A", out=np.empty(3, dtype=np.float32))


def _longest_stall(call):
    """Runs ``call`` in a thread and returns (how long it took, the longest time this thread
    could not run Python meanwhile)."""
    took = []

    def worker():
        t0 = time.perf_counter()
        call()
        took.append(time.perf_counter() - t0)

    t = threading.Thread(target=worker)
    last = time.perf_counter()
    stall = 0.0
    t.start()
    while t.is_alive():
        now = time.perf_counter()
        stall = max(stall, now - last)
        last = now
    t.join()
    return took[0], stall


def test_the_gil_is_released_during_calls():
    # ctypes.CDLL (unlike ctypes.PyDLL) releases the GIL around every foreign call: while a
    # long merge runs in another thread, this one keeps running Python. The control calls the
    # same function through PyDLL, which holds the GIL: this thread then stalls for about the
    # whole call, which shows the measurement sees a held GIL.
    assert type(_capi.lib) is ctypes.CDLL
    counts, channels = _large(2_000_000)
    a = deepcut.Image(counts, channels)
    b = deepcut.Image(counts, {k: v[::-1].copy() for k, v in channels.items()})
    hs = (ctypes.c_void_p * 2)(a._live, b._live)
    opts = deepcut.Options(threads=1).to_c()
    holding = ctypes.PyDLL(str(_capi.library_path)).deepcut_merge_flat
    holding.restype = ctypes.c_uint32
    holding.argtypes = _capi.lib.deepcut_merge_flat.argtypes

    def through(fn):
        out = ctypes.c_void_p()
        assert fn(hs, 2, ctypes.byref(opts), ctypes.byref(out)) == 0
        _capi.lib.deepcut_flat_free(out)

    took, stall = _longest_stall(lambda: through(_capi.lib.deepcut_merge_flat))
    took_held, stall_held = _longest_stall(lambda: through(holding))
    assert took > 0.05 and took_held > 0.05, (took, took_held)  # long enough to tell apart
    assert stall_held > 0.5 * took_held, (stall_held, took_held)
    assert stall < 0.5 * took, (stall, took)


def test_error_messages_stay_with_their_thread():
    errors = []

    def fail():
        try:
            one_pixel([[1, 2.0, 0, 0, 0]])
        except deepcut.Error as e:
            errors.append(e.message)

    threads = [threading.Thread(target=fail) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(errors) == 4 and all("alpha" in m for m in errors)


# -- the rest of the API


def test_round_trip_through_a_deep_file(tmp_path):
    counts = np.array([[2, 0], [1, 3]], dtype=np.uint32)
    z = np.float32([1, 2, 5, 1, 1.5, 9])
    a = np.float16([0.5, 0.25, 1, 0.125, 0.5, 0.75])
    ids = np.uint32([7, 8, 9, 10, 11, 4_000_000_000])
    img = deepcut.Image(counts, {"Z": z, "A": a, "id": ids}, window=(10, 20, 11, 21))
    assert img.channel_types == {"Z": np.float32, "A": np.float16, "id": np.uint32}
    path = tmp_path / "img.exr"
    for compression in ("none", "rle", "zips"):
        deepcut.write(img, path, compression=compression)
        back = deepcut.read(path)
        assert back.window == (10, 20, 11, 21)
        np.testing.assert_array_equal(back.sample_counts(), counts)
        np.testing.assert_array_equal(back.channel("Z"), z)
        np.testing.assert_array_equal(back.channel("A", dtype=np.float16), a)
        np.testing.assert_array_equal(back.channel("id"), ids)
    assert deepcut.read(path, part=0).total_samples == 6


def exr_attribute(path, name):
    """The value of attribute ``name`` in the header of a single-part OpenEXR file, or None."""
    data = path.read_bytes()
    at = 8  # magic number, version
    while data[at] != 0:
        name_end = data.index(b"\0", at)
        type_end = data.index(b"\0", name_end + 1)
        size = int.from_bytes(data[type_end + 1 : type_end + 5], "little")
        value = data[type_end + 5 : type_end + 5 + size]
        if data[at:name_end] == name:
            return value
        at = type_end + 5 + size
    return None


def test_round_trip_through_a_deep_tiled_file(tmp_path):
    # 5 x 3 pixels: tiles of 2 x 2 and of 4 x 1 leave the last column (and row) partial.
    counts = np.array([[1, 0, 2, 1, 0], [0, 3, 1, 0, 1], [2, 1, 0, 1, 1]], dtype=np.uint32)
    n = int(counts.sum())
    z = np.arange(1, n + 1, dtype=np.float32)
    a = np.linspace(0.0625, 1, n, dtype=np.float32)
    img = deepcut.Image(counts, {"Z": z, "A": a}, window=(-2, 4, 2, 6))
    path = tmp_path / "img.exr"
    deepcut.write(img, path)
    assert exr_attribute(path, b"type") == b"deepscanline" and exr_attribute(path, b"tiles") is None
    for tiles, size in ((2, (2, 2)), ((4, 1), (4, 1))):
        for compression in ("none", "rle", "zips"):
            img.write(path, compression=compression, tiles=tiles)
            assert exr_attribute(path, b"type") == b"deeptile"
            assert exr_attribute(path, b"tiles") == struct.pack("<IIB", *size, 0)  # one level
            back = deepcut.read(path)
            assert back.window == (-2, 4, 2, 6)
            np.testing.assert_array_equal(back.sample_counts(), counts)
            np.testing.assert_array_equal(back.channel("Z"), z)
            np.testing.assert_array_equal(back.channel("A"), a)
    with pytest.raises(deepcut.Error) as e:
        deepcut.write(img, tmp_path / "none.exr", tiles=(0, 2))
    assert e.value.status_name == "DEEPCUT_STATUS_INVALID_ARGUMENT" and not (tmp_path / "none.exr").exists()
    with pytest.raises(ValueError):
        deepcut.write(img, tmp_path / "none.exr", tiles=-1)  # would wrap to 2^32 - 1 in C
    for bad in ("16", (2, 2, 2), True, (2.0, 2)):
        with pytest.raises(TypeError):
            deepcut.write(img, tmp_path / "none.exr", tiles=bad)
    with pytest.raises(ValueError):
        deepcut.write(deepcut.flatten(img), tmp_path / "none.exr", tiles=2)


def test_flat_round_trip(tmp_path):
    img = one_pixel([[1, 0.5, 0.25, 0.125, 0.0625]])
    flat = deepcut.flatten(img)
    assert set(flat.channel_names) >= {"R", "G", "B", "A"}
    flat.write(tmp_path / "flat.exr", half=False)
    assert (tmp_path / "flat.exr").stat().st_size > 0


def test_merge_tidy_and_composite_deep():
    a = one_pixel([[2, 0.5, 0.5, 0, 0], [1, 0.5, 0, 0.5, 0]])  # unsorted
    tidy = deepcut.tidy(a)
    np.testing.assert_array_equal(tidy.channel("Z"), [1, 2])
    b = one_pixel([[3, 1, 0, 0, 1]])
    merged = deepcut.merge([a, b])
    assert merged.total_samples == 3
    # green .5 over red .5 over opaque blue: G .5, R .25, B .25, A 1
    flat = deepcut.flatten(merged)
    for ch, want in zip("RGBA", (0.25, 0.5, 0.25, 1.0)):
        assert_close(flat.channel(ch)[0, 0], want)
    deep, bound = deepcut.composite_deep([a, b])
    assert bound == 0  # points only: nothing inside a volume to approximate
    assert_close(deepcut.flatten(deep).channel("B")[0, 0], 0.25)


def test_reductions():
    # an opaque point hides the one behind it: cull at 1 drops it, the flat result unchanged
    img = one_pixel([[1, 1, 1, 0, 0], [2, 0.5, 0, 0.5, 0], [0.5, 0.001, 0, 0, 0.001]])
    culled, r = deepcut.cull(img, 1.0)
    assert (r.samples_in, r.samples_out, r.max_error) == (3, 2, 0)
    assert pixel(deepcut.flatten(culled), "R", "G", "B", "A") == pixel(deepcut.flatten(img), "R", "G", "B", "A")
    dropped, r = deepcut.drop_transparent(img, 0.01)
    assert (r.samples_in, r.samples_out) == (3, 2)
    assert r.max_error > 0
    merged, r = deepcut.consolidate(one_pixel([[1, 0.5, 0.5, 0, 0], [1.001, 0.5, 0, 0.5, 0]]), 0.01, 1.0)
    assert (r.samples_in, r.samples_out) == (2, 1)
    # compression keeps its promise: the verified error is within the tolerance
    volumes = one_pixel([[1, 2, 0.3, 0.2], [1.5, 4, 0.6, 0.1], [3, 5, 0.2, 0.05]], channels=("Z", "ZBack", "A", "R"))
    small, r = deepcut.compress(volumes, 0.01)
    assert r.samples_in == 3 and r.max_error <= 0.01
    assert abs(pixel(deepcut.flatten(small, model="linear"), "A")[0] - pixel(deepcut.flatten(volumes), "A")[0]) <= 0.01


def test_shadow_maps():
    # a point of alpha .5 at depth 2 over (0, 0): transmittance 1 in front, .5 at and behind it
    img = deepcut.Image(np.array([[1, 0]]), {"Z": np.float32([2]), "A": np.float32([0.5])})
    light = deepcut.shadow_map(img)
    assert light.window == (0, 0, 1, 0)
    assert light.transmittance(0, 0, 1.0) == (1.0, 1.0, 1.0)
    assert light.transmittance(0, 0, 2.0) == (0.5, 0.5, 0.5)
    assert light.transmittance(1, 0, 3.0) == (1.0, 1.0, 1.0)  # empty pixel
    assert light.transmittance(5, 5, 3.0) == (1.0, 1.0, 1.0)  # outside the window
    got = light.lookup([0, 0, 1], [0, 0, 0], [1, 3, 3])
    np.testing.assert_array_equal(got, [[1, 1, 1], [0.5, 0.5, 0.5], [1, 1, 1]])
    # halfway between the two pixels' centres: the mean of .5 and 1
    assert light.filtered(1.0, 0.5, 3.0) == (0.75, 0.75, 0.75)
    both = deepcut.merge_shadow_maps(iter([light, light]))
    assert both.transmittance(0, 0, 3.0) == (0.25, 0.25, 0.25)
    again = deepcut.ShadowMap.from_visibility(light.image())
    assert again.transmittance(0, 0, 3.0) == (0.5, 0.5, 0.5)
    small, r = both.compress(0.01)
    assert r.max_error <= 0.01
    with deepcut.Compositor(1, 1, colours=("R",), record=True) as comp:
        comp.add(0, 0, 2.0, (0.5,), 0.5)
        assert comp.shadow_map().transmittance(0, 0, 3.0) == (0.5, 0.5, 0.5)


def test_memory_limit_is_enforced_and_restored():
    previous = deepcut.set_memory_limit(1024)
    try:
        counts, channels = _large(4096)
        with pytest.raises(deepcut.Error) as e:
            deepcut.Image(counts, channels)
        assert e.value.status_name == "DEEPCUT_STATUS_OUT_OF_MEMORY"
    finally:
        deepcut.set_memory_limit(previous)
    assert deepcut.set_memory_limit(previous) == previous


def test_openimageio_round_trip():
    pytest.importorskip("OpenImageIO", reason="needs OpenImageIO's Python module")
    from deepcut import oiio

    counts = np.array([[2, 0, 1]], dtype=np.uint32)
    channels = {"Z": np.float32([1, 2, 4]), "A": np.float16([0.5, 0.25, 1]), "id": np.uint32([3, 4, 5])}
    img = deepcut.Image(counts, channels, window=(5, 7, 7, 7))
    buf = oiio.imagebuf_from_image(img)
    assert buf.deep and buf.deep_samples(5, 7, 0) == 2 and buf.deep_value(7, 7, 0, 0, 0) == 4.0
    back = deepcut.Image.from_deepdata(img.to_deepdata(), img.window)
    assert back.channel_types == img.channel_types
    for name, values in channels.items():
        np.testing.assert_array_equal(back.channel(name, dtype=values.dtype), values)
    np.testing.assert_array_equal(back.sample_counts(), counts)


def test_the_package_docstring_example():
    import doctest

    assert doctest.testmod(deepcut, verbose=False).failed == 0


def test_flat_ids_are_the_front_most_visible_sample():
    # Pixel 0: a clear sample (id 7) in front of a half-transparent one (id 9), then an
    # opaque one (id 11) behind: 9 is the first seen. Pixel 1: empty, no id (0).
    counts = np.array([[3, 0]], dtype=np.uint32)
    img = deepcut.Image(
        counts,
        {
            "Z": np.array([1, 2, 3], dtype=np.float32),
            "A": np.array([0, 0.5, 1], dtype=np.float32),
            "R": np.array([0, 0.25, 1], dtype=np.float32),
            "id": np.array([7, 9, 11], dtype=np.uint32),
        },
    )
    flat = deepcut.flatten(img)
    assert flat.id_names == ["id"]
    assert "id" not in flat.channel_names
    ids = flat.ids("id")
    assert ids.dtype == np.uint32 and ids.shape == (1, 2)
    assert ids.tolist() == [[9, 0]]
    with pytest.raises(deepcut.Error):
        flat.ids("objectid")
