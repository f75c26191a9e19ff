"""The shared real files: reading them, and the ADD identity against the command's outputs.

Flat files written by the command are read back with OpenImageIO's Python module (skipped
without it: deepcut reads deep files only).
"""

import subprocess

import numpy as np
import pytest

import deepcut


def read_flat(path):
    oiio = pytest.importorskip("OpenImageIO", reason="reading flat files back needs OpenImageIO's Python module")
    buf = oiio.ImageBuf(str(path))
    spec = buf.spec()
    pixels = buf.get_pixels(oiio.FLOAT)
    window = (spec.x, spec.y, spec.x + spec.width - 1, spec.y + spec.height - 1)
    return window, {n: pixels[:, :, i] for i, n in enumerate(spec.channelnames)}


def placed(window, plane, into):
    """``plane`` over ``window``, as an array over the window ``into`` (0 outside)."""
    out = np.zeros((into[3] - into[1] + 1, into[2] - into[0] + 1), dtype=np.float64)
    out[window[1] - into[1] : window[3] - into[1] + 1, window[0] - into[0] : window[2] - into[0] + 1] = plane
    return out


def test_flatten_equals_the_command(low_res_left_view, cli, tmp_path):
    # Same library function, same options, FLOAT output: bit for bit.
    balls = low_res_left_view[0]
    out = tmp_path / "balls.exr"
    subprocess.run([cli, "flatten", str(balls), "-o", str(out), "--float", "--quiet"], check=True)
    window, planes = read_flat(out)
    flat = deepcut.flatten(deepcut.read(balls))
    assert flat.window == window
    for ch in ("R", "G", "B", "A"):
        np.testing.assert_array_equal(flat.channel(ch), planes[ch])


def test_add_identity_against_merge_flat_of_the_command(low_res_left_view, cli, tmp_path):
    # The three cutouts (each image by the other two) add up to the merge. Each cutout and the
    # merge are rounded to f32 once, so per pixel the sum may be off by half an ulp of each of
    # the four values (the f64 engine's own error, < 1e-12 here, is far below).
    images = [deepcut.read(p) for p in low_res_left_view]
    merged = tmp_path / "merged.exr"
    flat_path = tmp_path / "merged-flat.exr"
    subprocess.run(
        [cli, "merge", *map(str, low_res_left_view), "-o", str(merged), "--flat", str(flat_path), "--float", "--quiet"],
        check=True,
    )
    window, planes = read_flat(flat_path)
    cutouts = [deepcut.cutout(img, [o for o in images if o is not img]) for img in images]
    assert deepcut.merge_flat(images).window == window
    for ch in ("R", "G", "B", "A"):
        want = planes[ch].astype(np.float64)
        total = np.zeros_like(want)
        slack = 0.5 * np.spacing(np.abs(planes[ch]).astype(np.float32)).astype(np.float64)
        for c in cutouts:
            part = placed(c.window, c.channel(ch), window)
            total += part
            slack += 0.5 * placed(c.window, np.spacing(np.abs(c.channel(ch))), window)
        err = np.abs(total - want)
        assert np.all(err <= slack + 1e-12), (ch, float(err.max()))
    # and the deep merge the command wrote reads back as the library's merge
    back = deepcut.read(merged)
    np.testing.assert_array_equal(back.sample_counts(), deepcut.merge(images).sample_counts())


def test_part_by_name_and_index(low_res_left_view):
    img = deepcut.read(low_res_left_view[2], part=0)
    assert img.total_samples == 49_152  # README: the Trunks sample count both loaders agree on
    with pytest.raises(deepcut.Error):
        deepcut.read(low_res_left_view[2], part="no such part")


def test_openimageio_deepdata_gives_the_same_image(low_res_left_view):
    # Both read the file's values without rounding: equal sample for sample.
    oiio = pytest.importorskip("OpenImageIO", reason="needs OpenImageIO's Python module")
    from deepcut.oiio import image_from_imagebuf

    trunks = low_res_left_view[2]
    buf = oiio.ImageBuf(str(trunks))
    assert buf.read(0, 0, True), buf.geterror()
    via_oiio = image_from_imagebuf(buf)
    ours = deepcut.read(trunks)
    assert via_oiio.window == ours.window
    np.testing.assert_array_equal(via_oiio.sample_counts(), ours.sample_counts())
    assert set(via_oiio.channel_names) == set(ours.channel_names)
    for name in ours.channel_names:
        np.testing.assert_array_equal(via_oiio.channel(name), ours.channel(name))


def fog(z0, z1, alpha, red):
    one = np.array([[1]], dtype=np.uint32)
    cols = {"Z": [z0], "ZBack": [z1], "A": [alpha], "R": [red], "G": [0.0], "B": [0.0]}
    return deepcut.Image(one, {k: np.array(v, dtype=np.float32) for k, v in cols.items()})


def test_images_keep_the_model_their_file_records_and_mix_in_one_call(tmp_path):
    lin, exp = fog(1.0, 3.0, 0.6, 0.3), fog(2.0, 4.0, 0.6, 0.05)
    assert lin.volume_model is None
    lin.volume_model = "linear"
    assert lin.volume_model == "linear"
    with pytest.raises(ValueError):
        lin.volume_model = "cubic"
    path = tmp_path / "lin.exr"
    deepcut.write(lin, path)
    back = deepcut.read(path)
    assert back.volume_model == "linear"
    # Each input under its own model: the same as naming the models on copies, and not the
    # answer of either model for both (the fogs overlap; their colours differ in proportion).
    mixed = deepcut.merge_flat([back, exp]).channel("R")[0, 0]
    both_lin = deepcut.merge_flat([back, exp], model="linear").channel("R")[0, 0]
    exp.volume_model = "linear"
    assert deepcut.merge_flat([back, exp]).channel("R")[0, 0] == both_lin
    assert mixed != both_lin
    back.volume_model = None
    exp.volume_model = None
    assert deepcut.merge_flat([back, exp]).channel("R")[0, 0] != mixed
