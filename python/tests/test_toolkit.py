"""The deep toolkit from Python: objects by id, depth slices, crops, recolouring, resizing
(with the error of clamped negative lobes), sample counts,
against results derived by hand and against the library's own identities (the mattes of a
partition add up to the flatten, slices merge back, a recoloured image flattens to its
target). Bounds as in the Rust tests: each stored value carries one f32 rounding."""

import numpy as np
import pytest

import deepcut

EPS = 2.0 ** -24


def image(samples_per_pixel, channels):
    counts = np.array([samples_per_pixel], dtype=np.uint32)
    return deepcut.Image(counts, channels)


def three_objects():
    # One pixel: ids 1, 2, 3 front to back, alphas 0.5, 0.5, 1.
    return image(
        [3],
        {
            "Z": np.float32([1, 2, 3]),
            "A": np.float32([0.5, 0.5, 1.0]),
            "R": np.float32([0.5, 0.25, 1.0]),
            "id": np.uint32([1, 2, 3]),
        },
    )


def test_mattes_are_the_objects_seen_and_add_up():
    img = three_objects()
    a = [float(deepcut.select(img, [i]).channel("A")[0, 0]) for i in (1, 2, 3)]
    # Seen alphas by hand: 0.5, then 0.5 of the 0.5 left, then the last quarter.
    assert a == [0.5, 0.25, 0.25]
    whole = deepcut.flatten(img)
    r = sum(float(deepcut.select(img, [i]).channel("R")[0, 0]) for i in (1, 2, 3))
    assert abs(r - float(whole.channel("R")[0, 0])) <= 4 * EPS * 2
    both = deepcut.select(img, [(1, 2)])
    assert float(both.channel("A")[0, 0]) == 0.75
    deep = deepcut.select(img, [2], deep=True)
    assert deep.total_samples == 1
    with pytest.raises(deepcut.Error):
        deepcut.select(img, [1], channel="nope")
    with pytest.raises(ValueError):
        deepcut.select(img, [(3, 1)])


def test_slices_of_a_partition_merge_back():
    vol = image(
        [2],
        {
            "Z": np.float32([1, 2]),
            "ZBack": np.float32([3, 2]),
            "A": np.float32([0.6, 0.5]),
            "R": np.float32([0.3, 0.2]),
        },
    )
    cuts = [-np.inf, 1.5, 2.0, 2.5, np.inf]
    parts = [deepcut.slice(vol, lo, hi) for lo, hi in zip(cuts, cuts[1:])]
    back = deepcut.merge_flat(parts)
    whole = deepcut.flatten(vol)
    for c in ("A", "R"):
        assert abs(float(back.channel(c)[0, 0]) - float(whole.channel(c)[0, 0])) <= 8 * EPS
    # The point at 2 lies in [2, 2.5) only.
    assert [p.total_samples for p in parts] == [1, 1, 2, 1]


def test_recolour_flattens_to_the_target_and_counts_are_counts():
    img = three_objects()
    target = deepcut.flat_image({"R": np.float32([[0.2]]), "A": np.float32([[0.9]])})
    same_alpha, missed = deepcut.recolour(img, deepcut.flat_image({"R": np.float32([[0.2]])}))
    assert missed == 0
    assert abs(float(deepcut.flatten(same_alpha).channel("R")[0, 0]) - 0.2) <= 3.01 * EPS * 0.2
    # An opaque pixel cannot take a lower alpha: counted, alphas kept.
    _, missed = deepcut.recolour(img, target, match_alpha=True)
    assert missed == 1
    counts = deepcut.sample_counts(img)
    assert counts.ids("samples").tolist() == [[3]]
    assert counts.ids("volumes").tolist() == [[0]]
    with pytest.raises(ValueError):
        deepcut.flat_image({"R": np.zeros((2, 2)), "A": np.zeros((3, 3))})


def test_resize_is_the_weighted_sum_of_pixels():
    # Two opaque points side by side, boxed into one pixel: their mean, by hand.
    counts = np.array([[1, 1]], dtype=np.uint32)
    img = deepcut.Image(counts, {"Z": np.float32([1, 2]), "A": np.float32([1, 1]), "R": np.float32([1, 0.5])})
    one = deepcut.resize(img, 1, 1, "box")
    assert float(deepcut.flatten(one).channel("R")[0, 0]) == 0.75
    with pytest.raises(ValueError):
        deepcut.resize(img, 1, 1, "lanczos")


def test_crops_copy_samples_and_leave_new_pixels_empty():
    # 2 x 1 pixels at x = 0, 1: two samples, then one; ids kept bit for bit.
    counts = np.array([[2, 1]], dtype=np.uint32)
    img = deepcut.Image(counts, {"Z": np.float32([1, 2, 3]), "A": np.float32([0.5, 1, 0.25]), "id": np.uint32([7, 8, 2**32 - 1])})
    wide = deepcut.crop(img, (-1, 0, 2, 1))
    assert wide.window == (-1, 0, 2, 1)
    assert wide.sample_counts().tolist() == [[0, 2, 1, 0], [0, 0, 0, 0]]
    assert wide.channel("id").tolist() == [7, 8, 2**32 - 1]
    right = deepcut.crop(img, (1, 0, 1, 0))
    assert right.channel("Z").tolist() == [3.0] and right.channel("id").tolist() == [2**32 - 1]
    assert deepcut.crop(img, (5, 5, 6, 6)).total_samples == 0
    flat = deepcut.crop(deepcut.flatten(img), (0, 0, 2, 0))
    assert flat.window == (0, 0, 2, 0)
    # Pixel 0: alphas 0.5 then 1, flattened 1 - 0.5 * 0 = 1; pixel 1: 0.25; pixel 2 is new.
    assert flat.channel("A")[0].tolist() == [1.0, 0.25, 0.0]
    assert flat.channel("Z")[0, 2] == np.inf
    with pytest.raises(ValueError):
        deepcut.crop(img, (0, 0, 1))


def _lanczos3(t):
    t = np.asarray(t, dtype=np.float64)
    return np.where(np.abs(t) < 3, np.sinc(t) * np.sinc(t / 3), 0.0)


def _resize_1d(values, out, clamp):
    # Output centres at (o + 1/2) * ratio, the filter widened by the ratio when shrinking.
    n = len(values)
    ratio = n / out
    scale = max(ratio, 1.0)
    rows = []
    for o in range(out):
        w = _lanczos3((np.arange(n) + 0.5 - (o + 0.5) * ratio) / scale)
        if clamp:
            w = np.maximum(w, 0.0)
        rows.append(w / w.sum())
    return np.array(rows) @ values


def test_resize_with_negative_lobes_reports_the_clamping_error():
    # A row of opaque and faint pixels, one point sample each: the flatten is the samples.
    a = np.float32([1, 1, 0.05, 0.05, 1, 0.05, 0.05, 0.05, 1, 1, 0.05, 0.05])
    r = a * np.float32(0.5)
    img = deepcut.Image(np.ones((1, len(a)), dtype=np.uint32), {"Z": np.float32(np.arange(len(a)) + 1), "A": a, "R": r})
    out, err = deepcut.resize_with_error(img, 5, 1, "lanczos3")
    flat = deepcut.flatten(out)
    want_a = _resize_1d(a.astype(np.float64), 5, clamp=False)
    got = np.concatenate([flat.channel("A")[0], flat.channel("R")[0]]).astype(np.float64)
    want = np.concatenate([want_a, _resize_1d(r.astype(np.float64), 5, clamp=False)])
    # Each flattened value carries a few f32 roundings of values below 1.3 (the weights' L1).
    assert abs(err - np.abs(got - want).max()) <= 8 * EPS
    clamped = _resize_1d(a.astype(np.float64), 5, clamp=True)
    assert np.abs(flat.channel("A")[0] - clamped).max() <= 8 * EPS
    assert err > 1e-3
    _, exact = deepcut.resize_with_error(img, 5, 1, "triangle")
    assert exact == 0.0


def test_files_by_blocks_of_rows_are_the_whole_files(low_res_left_view, tmp_path):
    balls = low_res_left_view[0]
    whole = deepcut.read(balls)
    deepcut.write(whole, tmp_path / "whole.exr")
    deepcut.write(deepcut.flatten(whole), tmp_path / "whole-flat.exr")
    reader = deepcut.Reader(balls)
    x0, y0, x1, y1 = reader.window
    deep = flat = None
    for y in range(y0, y1 + 1, 37):
        rows = reader.read_rows(y, min(y + 37, y1 + 1))
        f = deepcut.flatten(rows)
        if deep is None:
            deep = deepcut.DeepWriter(tmp_path / "rows.exr", reader.window, rows)
            flat = deepcut.FlatWriter(tmp_path / "rows-flat.exr", reader.window, f)
        deep.write(rows)
        flat.write(f)
    deep.finish()
    flat.finish()
    assert (tmp_path / "rows.exr").read_bytes() == (tmp_path / "whole.exr").read_bytes()
    assert (tmp_path / "rows-flat.exr").read_bytes() == (tmp_path / "whole-flat.exr").read_bytes()
    assert reader.sample_bytes(y0, y1 + 1) > 0
    with pytest.raises(deepcut.Error):
        reader.read_rows(5, 5)
    with pytest.raises(deepcut.Error):
        deepcut.Reader(tmp_path / "missing.exr")
