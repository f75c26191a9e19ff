"""Flat composites into the caller's NumPy arrays (deepcut.flatten_into and friends) against
the flat results deepcut returns: float32 bit for bit, float16 the float32 result rounded to
nearest even (NumPy's astype, the same rounding), over the image's window and larger, offset
and smaller ones, through strided, flipped and transposed views; keep_empty leaves the
pixels without samples as they were; bad arrays are refused before reaching C."""

import numpy as np
import pytest

import deepcut


def stacked(flat, names):
    """The flat result's channels `names` as (height, width, channels) float32."""
    return np.stack([flat.channel(n) for n in names], axis=-1)


def expected(flat, names, window):
    """What a target over `window` holds: the result inside its window, empty outside (0, Z
    +inf), 0 for a channel it lacks."""
    x0, y0, x1, y1 = window
    fx0, fy0, fx1, fy1 = flat.window
    have = flat.channel_names
    out = np.zeros((y1 - y0 + 1, x1 - x0 + 1, len(names)), dtype=np.float32)
    for k, n in enumerate(names):
        if n == "Z":
            out[..., k] = np.inf
    ys = slice(max(fy0, y0) - y0, min(fy1, y1) - y0 + 1)
    xs = slice(max(fx0, x0) - x0, min(fx1, x1) - x0 + 1)
    fys = slice(max(fy0, y0) - fy0, min(fy1, y1) - fy0 + 1)
    fxs = slice(max(fx0, x0) - fx0, min(fx1, x1) - fx0 + 1)
    for k, n in enumerate(names):
        if n in have and ys.start < ys.stop and xs.start < xs.stop:
            out[ys, xs, k] = flat.channel(n)[fys, fxs]
        elif n not in have:
            out[..., k] = 0
    return out


def occupied(images, window):
    """(height, width) bool: where some image has a sample, over `window`."""
    x0, y0, x1, y1 = window
    out = np.zeros((y1 - y0 + 1, x1 - x0 + 1), dtype=bool)
    for img in images:
        ix0, iy0, ix1, iy1 = img.window
        counts = img.sample_counts() > 0
        ys = slice(max(iy0, y0) - y0, min(iy1, y1) - y0 + 1)
        xs = slice(max(ix0, x0) - x0, min(ix1, x1) - x0 + 1)
        if ys.start < ys.stop and xs.start < xs.stop:
            out[ys, xs] |= counts[max(iy0, y0) - iy0 : min(iy1, y1) - iy0 + 1, max(ix0, x0) - ix0 : min(ix1, x1) - ix0 + 1]
    return out


def assert_bits(got, want):
    got = np.ascontiguousarray(got)
    want = np.ascontiguousarray(want.astype(got.dtype))
    view = np.uint32 if got.dtype == np.float32 else np.uint16
    mismatch = got.view(view) != want.view(view)
    assert not mismatch.any(), f"{mismatch.sum()} values differ, first at {np.argwhere(mismatch)[0]}"


@pytest.fixture
def scene(low_res_left_view):
    return [deepcut.read(p) for p in low_res_left_view]


def test_into_an_array_is_the_flatten(scene):
    balls = scene[0]
    flat = deepcut.flatten(balls)
    names = flat.channel_names
    h, w = flat.shape
    for dtype in (np.float32, np.float16):
        out = np.full((h, w, len(names)), -1, dtype=dtype)
        assert deepcut.flatten_into(balls, out) is out
        assert_bits(out, stacked(flat, names))
    assert deepcut.composite_channels([balls]) == names


def test_windows_and_views(scene):
    balls = scene[0]
    flat = deepcut.flatten(balls)
    x0, y0, x1, y1 = flat.window
    names = ["A", "R", "Q", "Z", "G"]
    windows = [
        (x0 - 9, y0 - 4, x1 + 13, y1 + 6),  # larger
        (x0 + 20, y0 + 11, x1 - 30, y1 - 7),  # smaller
        (x0 + 100, y0 - 50, x1 + 100, y1 - 50),  # offset
    ]
    for window in windows:
        h, w = window[3] - window[1] + 1, window[2] - window[0] + 1
        want = expected(flat, names, window)
        for dtype in (np.float32, np.float16):
            # Every other pixel of a padded array, channels reversed (negative strides).
            big = np.full((h, 2 * w + 1, len(names) + 2), 7, dtype=dtype)
            view = big[:, 1::2, len(names) - 1 :: -1]
            deepcut.flatten_into(balls, view, channels=names[::-1], window=window)
            assert_bits(view[..., ::-1], want)
            assert (big[:, 0::2] == 7).all() and (big[..., len(names) :] == 7).all()
            # Column-major: a transposed (width, height, channels) array.
            t = np.zeros((w, h, len(names)), dtype=dtype).transpose(1, 0, 2)
            deepcut.flatten_into(balls, t, channels=names, window=window)
            assert_bits(t, want)
            # Flipped rows, one channel as a 2-D array.
            plane = np.zeros((h, w), dtype=dtype)[::-1]
            deepcut.flatten_into(balls, plane, channels="A", window=window)
            assert_bits(plane, want[..., 0])


def test_keep_empty_leaves_a_sentinel(scene):
    trunks = scene[2]
    frame = (-448, -252, 1471, 827)
    sparse = deepcut.crop(trunks, frame)
    flat = deepcut.flatten(sparse)
    names = ["R", "G", "B", "A", "Z"]
    out = np.full((1080, 1920, 5), np.nan, dtype=np.float32)
    deepcut.flatten_into(sparse, out, channels=names, window=frame, keep_empty=True)
    has = occupied([sparse], frame)
    assert 0 < has.sum() < has.size / 4
    assert np.isnan(out[~has]).all()
    assert_bits(out[has], stacked(flat, names)[has])
    # Without keep_empty every pixel is written.
    deepcut.flatten_into(sparse, out, channels=names, window=frame)
    assert_bits(out, stacked(flat, names))


def test_merge_and_cutout_into(scene):
    balls, leaves, trunks = scene
    merged = deepcut.merge_flat(scene)
    names = merged.channel_names
    assert deepcut.composite_channels(scene) == names
    out = np.zeros(merged.shape + (len(names),), dtype=np.float32)
    deepcut.merge_flat_into(scene, out, window=merged.window)
    assert_bits(out, stacked(merged, names))
    cut = deepcut.cutout(trunks, [balls, leaves])
    out = np.zeros(cut.shape + (len(cut.channel_names),), dtype=np.float16)
    deepcut.cutout_into(trunks, [balls, leaves], out, window=cut.window, keep_empty=True)
    has = occupied(scene, cut.window)
    assert_bits(out[has], stacked(cut, cut.channel_names)[has])
    assert (out[~has] == 0).all()
    out = np.zeros(cut.shape + (len(cut.channel_names),), dtype=np.float32)
    deepcut.composite_into([trunks, balls, leaves], out, parts=["element", "holdout", "holdout"], window=cut.window)
    assert_bits(out, stacked(cut, cut.channel_names))


def test_the_default_window_starts_at_the_inputs_corner():
    counts = np.array([[1, 0], [0, 1]], dtype=np.uint32)
    img = deepcut.Image(
        counts,
        {"Z": np.float32([1, 2]), "A": np.float32([0.5, 1]), "R": np.float32([0.25, 0.5])},
        window=(10, 20, 11, 21),
    )
    out = np.zeros((3, 3, 3), dtype=np.float32)
    deepcut.flatten_into(img, out)
    want = expected(deepcut.flatten(img), deepcut.flatten(img).channel_names, (10, 20, 12, 22))
    assert_bits(out, want)


def test_bad_arrays_are_refused():
    img = deepcut.Image(np.array([[1]]), {"Z": np.float32([1]), "A": np.float32([0.5])})
    with pytest.raises(TypeError):
        deepcut.flatten_into(img, np.zeros((1, 1, 2), dtype=np.float64))
    with pytest.raises(TypeError):
        deepcut.flatten_into(img, [[0.0, 0.0]])
    ro = np.zeros((1, 1, 2), dtype=np.float32)
    ro.flags.writeable = False
    with pytest.raises(ValueError):
        deepcut.flatten_into(img, ro)
    with pytest.raises(ValueError):
        deepcut.flatten_into(img, np.zeros((1, 1, 3), dtype=np.float32))  # A, Z: two channels
    with pytest.raises(ValueError):
        deepcut.flatten_into(img, np.zeros((1, 1, 2), dtype=np.float32), window=(0, 0, 1, 1))
    with pytest.raises(deepcut.Error) as e:
        deepcut.composite_into([img], np.zeros((1, 1, 2), dtype=np.float32), parts=["holdout"], channels=["A", "Z"])
    assert e.value.status_name == "DEEPCUT_STATUS_INVALID_ARGUMENT"
    # A name twice is two places with the same value.
    twice = deepcut.flatten_into(img, np.zeros((1, 1, 2), dtype=np.float32), channels=["A", "A"])
    assert twice.tolist() == [[[0.5, 0.5]]]
