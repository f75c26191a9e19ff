"""deepen, translate, depth_transform, grade, keymix and points from Python, in memory and
through deepcut.files: each operation's identity on hand-made images and on the shared
LowRes scene, bad settings refused, and deepen compared with OpenImageIO's
``ImageBufAlgo.deepen`` sample for sample where both define the same thing (one point sample
per pixel that holds anything, at its Z or at a constant depth)."""

import math
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

import deepcut
from tool_venvs import tool_venv

PEER_DEEPEN = Path(__file__).resolve().parent / "peer_deepen.py"


def bits(a):
    return np.ascontiguousarray(a, dtype=np.float32).view(np.uint32)


def small_flat(with_z=True):
    """A 4 x 3 flat image: colour and alpha, an empty pixel, an additive one (colour, no
    alpha), and (with_z) a Z channel; empty pixels at Z = +inf, as a flatten writes them."""
    rng = np.random.default_rng(7)
    a = rng.uniform(0.0, 1.0, (3, 4)).astype(np.float32)
    a[1, 2] = 0.0
    rgb = [(a * rng.uniform(0.0, 1.0, (3, 4))).astype(np.float32) for _ in range(3)]
    for c in rgb:
        c[1, 2] = 0.0
    rgb[0][0, 3], a[0, 3] = 0.5, 0.0  # additive
    channels = {"R": rgb[0], "G": rgb[1], "B": rgb[2], "A": a}
    if with_z:
        z = rng.uniform(1.0, 9.0, (3, 4)).astype(np.float32)
        z[1, 2] = np.inf
        channels["Z"] = z
    return channels


def test_deepen_flattens_back_bit_for_bit():
    planes = small_flat()
    flat = deepcut.flat_image(planes, origin=(-2, 5))
    deep = deepcut.deepen(flat)
    assert deep.window == flat.window
    counts = deep.sample_counts()
    assert counts[1, 2] == 0 and counts.sum() == 11
    back = deepcut.flatten(deep)
    for c in "RGBA":
        np.testing.assert_array_equal(bits(back.channel(c)), bits(planes[c]), err_msg=c)
    # Volumes at a constant depth: alpha and colour back bit for bit under either model.
    for model in deepcut.MODELS:
        v = deepcut.deepen(flat, z=20.0, thickness=1.5, model=model)
        assert v.volume_model == model
        assert np.all(v.channel("ZBack") == 21.5)
        back = deepcut.flatten(v, model=model)
        for c in "RGBA":
            np.testing.assert_array_equal(bits(back.channel(c)), bits(planes[c]), err_msg=c)
    with pytest.raises(deepcut.Error, match="thickness"):
        deepcut.deepen(flat, thickness=-1.0)
    no_z = deepcut.flat_image(small_flat(with_z=False))
    with pytest.raises(deepcut.Error, match="no Z channel"):
        deepcut.deepen(no_z)


def oiio_samples(buf):
    """Every pixel's samples of an OpenImageIO deep ImageBuf: {channel: [per-pixel tuples]}."""
    spec = buf.spec()
    dd = buf.deepdata()
    out = {}
    for c, name in enumerate(spec.channelnames):
        out[name] = [tuple(dd.deep_value(p, c, s) for s in range(dd.samples(p))) for p in range(dd.pixels)]
    return out


def deepcut_samples(img):
    """The same for a deepcut image."""
    counts = img.sample_counts().ravel()
    starts = np.zeros(counts.size + 1, dtype=np.int64)
    starts[1:] = np.cumsum(counts, dtype=np.int64)
    out = {}
    for name in img.channel_names:
        v = img.channel(name)
        out[name] = [tuple(float(x) for x in v[starts[p] : starts[p + 1]]) for p in range(counts.size)]
    return out


def oiio_flat(planes):
    """``planes`` as an OpenImageIO flat ImageBuf of FLOAT channels, in that order."""
    oiio = pytest.importorskip("OpenImageIO", reason="the comparison needs OpenImageIO's Python module")
    names = list(planes)
    h, w = planes[names[0]].shape
    spec = oiio.ImageSpec(w, h, len(names), oiio.FLOAT)
    spec.channelnames = tuple(names)
    buf = oiio.ImageBuf(spec)
    buf.set_pixels(oiio.ROI(0, w, 0, h), np.stack([planes[n] for n in names], axis=-1))
    return oiio, buf


def same_samples(ours, theirs, names):
    assert [len(p) for p in ours[names[0]]] == [len(p) for p in theirs[names[0]]], "sample counts"
    for n in names:
        for p, (a, b) in enumerate(zip(ours[n], theirs[n])):
            assert bits(np.array(a)).tolist() == bits(np.array(b)).tolist(), f"{n}, pixel {p}"


def test_deepen_matches_openimageio_sample_for_sample():
    # From the Z channel: OpenImageIO gives a sample where a channel other than Z is not 0, or
    # where Z is not 0 and below 1e30; with empty pixels at +inf, as a flatten writes them,
    # both give one point sample per pixel that holds anything, at its Z.
    planes = small_flat()
    oiio, buf = oiio_flat(planes)
    theirs = oiio_samples(oiio.ImageBufAlgo.deepen(buf))
    ours = deepcut_samples(deepcut.deepen(deepcut.flat_image(planes)))
    same_samples(ours, theirs, ["R", "G", "B", "A", "Z"])
    # At a constant depth, for an image without Z (OpenImageIO adds the channel).
    planes = small_flat(with_z=False)
    oiio, buf = oiio_flat(planes)
    theirs = oiio_samples(oiio.ImageBufAlgo.deepen(buf, 3.5))
    ours = deepcut_samples(deepcut.deepen(deepcut.flat_image(planes), z=3.5))
    same_samples(ours, theirs, ["R", "G", "B", "A", "Z"])


def test_deepen_matches_openimageio_on_the_flatten_of_balls(low_res_left_view, tmp_path):
    oiio = pytest.importorskip("OpenImageIO", reason="the comparison needs OpenImageIO's Python module")
    flat = tmp_path / "balls-flat.exr"
    deepcut.files.flatten(low_res_left_view[0], flat, flat_type="float")
    start = time.perf_counter()
    ours_img = deepcut.deepen(deepcut.read_flat(flat))
    ours_time = time.perf_counter() - start
    start = time.perf_counter()
    theirs_buf = oiio.ImageBufAlgo.deepen(oiio.ImageBuf(str(flat)))
    theirs_time = time.perf_counter() - start
    assert theirs_buf.spec().deep
    theirs, ours = oiio_samples(theirs_buf), deepcut_samples(ours_img)
    names = ["R", "G", "B", "A", "Z"]
    same_samples(ours, theirs, names)
    n = sum(len(p) for p in ours["Z"])
    print(
        f"[figures] deepen of the flatten of Balls.exr against OpenImageIO's ImageBufAlgo.deepen: "
        f"{n} samples in {len(ours['Z'])} pixels, every value equal bit for bit "
        f"(deepcut {ours_time * 1e3:.1f} ms, OpenImageIO {theirs_time * 1e3:.1f} ms, in memory)"
    )


def test_deepen_matches_todays_openimageio_sample_for_sample(low_res_left_view, tmp_path):
    # OpenImageIO 3.2's deepen (the wheel, run in its own venv) on the same flat files: the
    # hand-made image with Z and without (at a constant depth), and the flatten of Balls.
    python = tool_venv("peers") / "python"
    cases = []
    with_z = tmp_path / "small-z.exr"
    deepcut.flat_image(small_flat(), origin=(-2, 5)).write(with_z, half=False)
    cases.append((with_z, None))
    no_z = tmp_path / "small.exr"
    deepcut.flat_image(small_flat(with_z=False)).write(no_z, half=False)
    cases.append((no_z, 3.5))
    balls = tmp_path / "balls-flat.exr"
    deepcut.files.flatten(low_res_left_view[0], balls, flat_type="float")
    cases.append((balls, None))
    for path, z in cases:
        target = tmp_path / f"{path.stem}.npz"
        args = [str(python), str(PEER_DEEPEN), str(path), str(target)] + ([] if z is None else [str(z)])
        r = subprocess.run(args, capture_output=True, text=True)
        assert r.returncode == 0, f"{args}: {r.stderr}"
        theirs = np.load(target)
        start = time.perf_counter()
        ours = deepcut.deepen(deepcut.read_flat(path), z=z)
        seconds = time.perf_counter() - start
        np.testing.assert_array_equal(ours.sample_counts(), theirs["counts"], err_msg=f"{path.name}: counts")
        names = sorted(k[len("channel|") :] for k in theirs.files if k.startswith("channel|"))
        assert names == sorted(ours.channel_names), path.name
        for n in names:
            a, b = bits(ours.channel(n)), bits(theirs[f"channel|{n}"])
            assert np.array_equal(a, b), f"{path.name}: channel {n}: {int((a != b).sum())} samples differ"
        print(
            f"[figures] deepen of {path.name} against OpenImageIO {theirs['version']} (ImageBufAlgo.deepen): "
            f"{int(theirs['counts'].sum())} samples in {theirs['counts'].size} pixels, "
            f"{len(names)} channels, every value equal bit for bit "
            f"(deepcut {seconds * 1e3:.1f} ms, OpenImageIO {float(theirs['seconds']) * 1e3:.1f} ms, in memory)"
        )


def test_deepen_file_to_file_flattens_back(low_res_left_view, tmp_path):
    flat, deep, back = tmp_path / "f.exr", tmp_path / "d.exr", tmp_path / "b.exr"
    deepcut.files.flatten(low_res_left_view[0], flat)
    s = deepcut.files.deepen(flat, deep)
    a = deepcut.read_flat(flat)
    # One sample for every pixel whose alpha or colour is not 0.
    held = np.zeros(a.channel("A").shape, dtype=bool)
    for c in "RGBA":
        held |= a.channel(c) != 0
    assert s.output_samples == int(held.sum())
    deepcut.files.flatten(deep, back)
    b = deepcut.read_flat(back)
    for c in a.channel_names:
        np.testing.assert_array_equal(bits(a.channel(c)), bits(b.channel(c)), err_msg=c)
    v = tmp_path / "v.exr"
    deepcut.files.deepen(flat, v, thickness=2.0, model="linear")
    assert deepcut.read(v).volume_model == "linear"


def tiny():
    """2 x 1 pixels: two samples, then one; an id channel."""
    return deepcut.Image(
        np.array([[2, 1]]),
        {
            "Z": np.float32([1, 2, 3]),
            "A": np.float32([0.5, 1, 0.25]),
            "R": np.float32([0.5, 0, 0]),
            "G": np.float32([0, 0, 0.25]),
            "B": np.float32([0, 1, 0]),
            "id": np.uint32([7, 8, 9]),
        },
    )


def test_translations_and_depth_transforms():
    img = tiny()
    moved = deepcut.translate(img, 5, -2)
    assert moved.window == (5, -2, 6, -2)
    for c in img.channel_names:
        np.testing.assert_array_equal(moved.channel(c), img.channel(c))
    half = deepcut.translate(img, 0.5, 0.0, filter="box")
    assert half.window[0] <= 0 and half.total_samples > 0
    with pytest.raises(deepcut.Error, match="non-negative"):
        deepcut.translate(img, 0.5, 0.0, filter="lanczos3")
    deeper = deepcut.depth_transform(img, 2.0, 1.0)
    np.testing.assert_array_equal(deeper.channel("Z"), np.float32([3, 5, 7]))
    a, b = deepcut.flatten(img), deepcut.flatten(deeper)
    for c in "RGBA":
        np.testing.assert_array_equal(bits(a.channel(c)), bits(b.channel(c)))
    for bad in (0.0, -1.0, math.nan):
        with pytest.raises(deepcut.Error, match="above 0") as e:
            deepcut.depth_transform(img, bad, 0.0)
        assert e.value.status_name == "DEEPCUT_STATUS_INVALID_ARGUMENT"


def test_grade_and_keymix():
    img = tiny()
    same = deepcut.grade(img)
    for c in img.channel_names:
        np.testing.assert_array_equal(same.channel(c), img.channel(c))
    doubled = deepcut.grade(img, gain=2.0)
    np.testing.assert_array_equal(doubled.channel("R"), np.float32([1, 0, 0]))
    np.testing.assert_array_equal(doubled.channel("A"), img.channel("A"))
    zero = deepcut.flat_image({"m": np.zeros((1, 2), np.float32)})
    masked = deepcut.grade(img, gain=(3, 2, 1), gamma=2.2, mask=zero, mask_channel="m")
    for c in img.channel_names:
        np.testing.assert_array_equal(masked.channel(c), img.channel(c))
    ranged = deepcut.grade(img, gain=2.0, near=1.5)
    np.testing.assert_array_equal(ranged.channel("B"), np.float32([0, 2, 0]))
    for bad in ({"gamma": 0.0}, {"mix": 2.0}, {"near": 3.0, "far": 3.0}, {"gain": (1, 2)}):
        with pytest.raises((deepcut.Error, ValueError)):
            deepcut.grade(img, **bad)
    other = deepcut.depth_transform(img, 1.0, 10.0)
    mask = deepcut.flat_image({"A": np.float32([[1, 0]])})
    mixed = deepcut.keymix(img, other, mask)
    np.testing.assert_array_equal(mixed.channel("Z"), np.float32([1, 2, 13]))
    np.testing.assert_array_equal(mixed.channel("id"), np.uint32([7, 8, 9]))
    with pytest.raises(deepcut.Error, match="within 0 to 1"):
        deepcut.keymix(img, other, deepcut.flat_image({"A": np.float32([[1, np.nan]])}))


def ortho(size):
    """An orthographic camera over size x size pixels looking down +z: pixel (x, y)'s centre
    is world (x + 1/2, y + 1/2) at every depth."""
    s = float(size)
    to_camera = np.array([[1, 0, 0, 0], [0, -1, 0, 0], [0, 0, 1, 0], [-s / 2, s / 2, 0, 1]])
    to_ndc = np.diag([1 / s, 1 / s, 1, 1])
    return deepcut.Camera(to_camera, to_ndc, (0, 0, size - 1, size - 1))


def test_points_in_memory_and_as_ply(tmp_path):
    img = tiny()
    p = deepcut.points(img, ortho(4))
    assert len(p) == 3
    np.testing.assert_array_equal(p.positions, np.float32([[0.5, 0.5, 1], [0.5, 0.5, 2], [1.5, 0.5, 3]]))
    np.testing.assert_array_equal(p.colours[0], np.float32([1, 0, 0]))
    np.testing.assert_array_equal(p.alphas, np.float32([0.5, 1, 0.25]))
    assert p.id_names == ["id"]
    np.testing.assert_array_equal(p.ids("id"), np.uint32([7, 8, 9]))
    path = tmp_path / "p.ply"
    p.write_ply(path)
    data = path.read_bytes()
    head = data[: data.index(b"end_header\n") + 11].decode()
    assert "element vertex 3\n" in head and "property uint id\n" in head
    assert len(data) - len(head) == 3 * (7 * 4 + 3 + 4)


def test_file_calls_on_the_lowres_scene(low_res_left_view, tmp_path):
    balls, leaves, _ = low_res_left_view
    there, back = tmp_path / "there.exr", tmp_path / "back.exr"
    deepcut.files.translate(balls, there, 9, -4)
    deepcut.files.translate(there, back, -9, 4)
    a, b = deepcut.read(balls), deepcut.read(back)
    assert a.window == b.window
    for c in a.channel_names:
        np.testing.assert_array_equal(a.channel(c), b.channel(c))
    deeper = tmp_path / "deeper.exr"
    deepcut.files.depth_transform(balls, deeper, 2.0, 10.0)
    np.testing.assert_array_equal(deepcut.read(deeper).channel("Z"), a.channel("Z") * 2 + 10)
    with pytest.raises(deepcut.Error, match="above 0"):
        deepcut.files.depth_transform(balls, tmp_path / "never.exr", 0.0)
    assert not (tmp_path / "never.exr").exists()
    # Grade: the identity changes nothing; a mask of another frame is refused.
    same = tmp_path / "same.exr"
    deepcut.files.grade(balls, same)
    for c in a.channel_names:
        np.testing.assert_array_equal(deepcut.read(same).channel(c), a.channel(c))
    small = tmp_path / "small.exr"
    deepcut.flat_image({"m": np.ones((10, 10), np.float32)}).write(small)
    with pytest.raises(deepcut.Error, match="frame"):
        deepcut.files.grade(balls, tmp_path / "never.exr", gain=2, mask=small, mask_channel="m")
    # Keymix by a full-frame mask of ones: Balls' samples, over the union of the windows.
    ones = tmp_path / "ones.exr"
    deepcut.flat_image({"A": np.ones((576, 1024), np.float32)}).write(ones)
    mixed = tmp_path / "mixed.exr"
    s = deepcut.files.keymix(balls, leaves, mixed, mask=ones)
    assert s.output_samples == a.total_samples
    # Points: Balls records no camera; given one, every sample a point.
    with pytest.raises(deepcut.Error, match="worldToCamera and worldToNDC"):
        deepcut.files.points(balls, tmp_path / "never.ply")
    with pytest.raises(deepcut.Error, match="worldToCamera"):
        deepcut.read_camera(balls)
    s = deepcut.files.points(balls, tmp_path / "balls.ply", camera=ortho(1024))
    assert s.count == a.total_samples


def test_bad_settings_are_refused_in_memory():
    """Each bad setting is one deepcut.Error (or a ValueError before the call), naming it."""
    img, flat = tiny(), deepcut.flat_image(small_flat())
    for kwargs, says in (
        ({"thickness": math.nan}, "thickness"),
        ({"thickness": math.inf}, "thickness"),
        ({"z": math.inf}, "depth"),
        ({"model": "cubic"}, "model"),
    ):
        with pytest.raises((deepcut.Error, ValueError), match=says):
            deepcut.deepen(flat, **kwargs)
    with pytest.raises(deepcut.Error):
        deepcut.translate(img, math.nan, 0.0)
    with pytest.raises(deepcut.Error, match="finite"):
        deepcut.depth_transform(img, 1.0, math.inf)
    small = deepcut.flat_image({"A": np.ones((1, 1), np.float32)})
    with pytest.raises(deepcut.Error):
        deepcut.grade(img, gain=2.0, mask=small)
    with pytest.raises(deepcut.Error):
        deepcut.keymix(img, img, small)
    with pytest.raises(deepcut.Error, match="no channel"):
        deepcut.grade(img, gain=2.0, mask=deepcut.flat_image({"A": np.ones((1, 2), np.float32)}), mask_channel="Q")
    cam = ortho(4)
    bad = deepcut.Camera(cam.world_to_camera, np.full((4, 4), np.nan), cam.display)
    with pytest.raises(deepcut.Error, match="worldToNDC"):
        deepcut.points(img, bad)
    with pytest.raises(ValueError, match="4 x 4"):
        deepcut.points(img, deepcut.Camera(np.eye(3), cam.world_to_ndc, cam.display))
