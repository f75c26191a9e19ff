"""deepcut.files, deepcut.read_flat and deepcut.Manifest on the shared real files: the scene
merged file to file is the in-memory merge written the same way (and the command's output,
byte for byte); the callback sees every block; stopping it, or an exception in it, leaves no
output and an existing one as it was; the objectID manifest of objectid.deep.exr.

Flat files are read back with OpenImageIO's Python module (skipped without it)."""

import subprocess

import numpy as np
import pytest

import deepcut


def read_with_oiio(path):
    """(window, {channel: float32 plane}, {channel: stored type name}) as OpenImageIO reads a flat file."""
    oiio = pytest.importorskip("OpenImageIO", reason="reading flat files back needs OpenImageIO's Python module")
    buf = oiio.ImageBuf(str(path))
    spec = buf.spec()
    pixels = buf.get_pixels(oiio.FLOAT)
    window = (spec.x, spec.y, spec.x + spec.width - 1, spec.y + spec.height - 1)
    formats = [str(f) for f in spec.channelformats] or [str(spec.format)] * spec.nchannels
    planes = {n: np.ascontiguousarray(pixels[:, :, i]) for i, n in enumerate(spec.channelnames)}
    return window, planes, dict(zip(spec.channelnames, formats))


def bits(a):
    return np.ascontiguousarray(a, dtype=np.float32).view(np.uint32)


def assert_same_bits(a, b, what=""):
    assert a.shape == b.shape, what
    np.testing.assert_array_equal(bits(a), bits(b), err_msg=what)


def test_merge_is_the_in_memory_merge_written_the_same_way(low_res_left_view, tmp_path):
    deep, flat = tmp_path / "merged.exr", tmp_path / "merged-flat.exr"
    summary = deepcut.files.merge(low_res_left_view, deep, flat, flat_type="float")

    images = [deepcut.read(p) for p in low_res_left_view]
    memory = deepcut.merge_flat(images)
    deepcut.write(memory, tmp_path / "in-memory-flat.exr", half=False)
    window, planes, types = read_with_oiio(flat)
    w2, want, types2 = read_with_oiio(tmp_path / "in-memory-flat.exr")
    assert window == w2 == memory.window
    assert types == types2 and set(types.values()) == {"float"}
    assert sorted(planes) == sorted(want) == sorted(memory.channel_names)
    for ch in want:
        assert_same_bits(planes[ch], want[ch], ch)
        assert_same_bits(planes[ch], memory.channel(ch), ch)
    # read_flat gives what OpenImageIO reads
    back = deepcut.read_flat(flat)
    assert back.window == window
    for ch in want:
        assert_same_bits(back.channel(ch), planes[ch], ch)

    # The deep output is the in-memory merge written in its channels' types, sample for sample.
    merged = deepcut.merge(images)
    merged.write(tmp_path / "in-memory.exr")
    ours, theirs = deepcut.read(deep), deepcut.read(tmp_path / "in-memory.exr")
    np.testing.assert_array_equal(ours.sample_counts(), merged.sample_counts())
    assert ours.channel_types == theirs.channel_types
    for ch in theirs.channel_names:
        assert_same_bits(ours.channel(ch), theirs.channel(ch), ch)

    assert summary.input_samples == sum(i.total_samples for i in images)
    assert summary.output_samples == merged.total_samples
    assert summary.parts == 1 and summary.count == 0 and summary.steps == ()


def test_merge_writes_the_bytes_the_command_writes(low_res_left_view, cli, tmp_path):
    # The command is a thin layer over the same library call: the same options give the same files.
    subprocess.run(
        [cli, "merge", *map(str, low_res_left_view), "-o", str(tmp_path / "cli.exr"), "--flat", str(tmp_path / "cli-flat.exr"), "--quiet"],
        check=True,
    )
    deepcut.files.merge(low_res_left_view, tmp_path / "call.exr", tmp_path / "call-flat.exr")
    assert (tmp_path / "call.exr").read_bytes() == (tmp_path / "cli.exr").read_bytes()
    assert (tmp_path / "call-flat.exr").read_bytes() == (tmp_path / "cli-flat.exr").read_bytes()


def test_the_callback_sees_every_block(low_res_left_view, tmp_path):
    events = []
    deepcut.files.merge(low_res_left_view, flat=tmp_path / "flat.exr", block_rows=100, progress=events.append)
    progress = [e for e in events if e.kind == "progress"]
    assert len(progress) == 7  # 576 rows by 100, then the outputs finished
    assert [e.done for e in progress] == [0, 100, 200, 300, 400, 500, 576]
    assert {e.total for e in progress} == {576}
    assert "block 6 of 6" in progress[-2].text
    assert "finishing" in progress[-1].text
    assert all(isinstance(e, deepcut.files.Event) for e in events)
    # the same file as one block
    deepcut.files.merge(low_res_left_view, flat=tmp_path / "whole.exr", block_rows=0)
    assert (tmp_path / "flat.exr").read_bytes() == (tmp_path / "whole.exr").read_bytes()


def test_returning_false_stops_the_call_and_writes_nothing(low_res_left_view, tmp_path):
    existing = tmp_path / "flat.exr"
    existing.write_bytes(b"an existing file\n")
    calls = []

    def stop(event):
        calls.append(event)
        return False

    with pytest.raises(deepcut.Error) as raised:
        deepcut.files.merge(low_res_left_view, tmp_path / "deep.exr", existing, progress=stop)
    assert raised.value.status_name == "DEEPCUT_STATUS_CANCELLED"
    assert raised.value.status == deepcut._capi.STATUS_CANCELLED
    assert len(calls) == 1
    assert existing.read_bytes() == b"an existing file\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["flat.exr"]  # no deep.exr, no temporaries
    # True and None go on
    for answer in (True, None):
        deepcut.files.flatten(low_res_left_view[0], tmp_path / f"{answer}.exr", progress=lambda e, a=answer: a)
        assert (tmp_path / f"{answer}.exr").exists()


class Thrown(Exception):
    pass


def test_an_exception_in_the_callback_is_raised_after_the_call_and_writes_nothing(low_res_left_view, tmp_path):
    calls = []

    def fail(event):
        calls.append(event)
        raise Thrown("from the callback")

    with pytest.raises(Thrown, match="from the callback") as raised:
        deepcut.files.merge(low_res_left_view, tmp_path / "deep.exr", tmp_path / "flat.exr", progress=fail)
    assert len(calls) == 1
    assert list(tmp_path.iterdir()) == []
    assert any(entry.name == "fail" for entry in raised.traceback)  # where it was raised
    # The library's own failures are still deepcut.Error.
    with pytest.raises(deepcut.Error) as missing:
        deepcut.files.flatten(tmp_path / "no such file.exr", tmp_path / "out.exr")
    assert missing.value.status_name == "DEEPCUT_STATUS_IO"


def test_options_are_checked_and_reach_the_call(low_res_left_view, tmp_path):
    balls = low_res_left_view[0]
    with pytest.raises(TypeError, match="unknown option"):
        deepcut.files.flatten(balls, tmp_path / "x.exr", colour="red")
    with pytest.raises(ValueError):
        deepcut.files.tidy(balls, tmp_path / "x.exr", tiles="tiled")
    with pytest.raises(ValueError):
        deepcut.files.tidy(balls, tmp_path / "x.exr", block_rows=-3)
    with pytest.raises(ValueError, match="flat type"):
        deepcut.files.flatten(balls, tmp_path / "x.exr", flat_type="double")
    with pytest.raises(deepcut.Error):
        deepcut.files.flatten(balls, tmp_path / "x.exr", part="no such part")
    with pytest.raises(deepcut.Error):
        deepcut.files.tidy(balls, tmp_path / "x.exr", tiles=(0, 16))
    with pytest.raises(TypeError):
        deepcut.files.merge(str(balls), flat=tmp_path / "x.exr")  # one path, not a list
    assert list(tmp_path.iterdir()) == []

    oiio = pytest.importorskip("OpenImageIO")
    deepcut.files.tidy(balls, tmp_path / "tiled.exr", tiles=(32, 16), compression="rle", part=0)
    spec = oiio.ImageInput.open(str(tmp_path / "tiled.exr")).spec()
    assert (spec.tile_width, spec.tile_height) == (32, 16)
    assert spec.getattribute("compression") == "rle"
    np.testing.assert_array_equal(
        deepcut.read(tmp_path / "tiled.exr").sample_counts(), deepcut.tidy(deepcut.read(balls)).sample_counts()
    )
    deepcut.files.flatten(balls, tmp_path / "half.exr", flat_type="half", empty_depth=1e4)
    _, planes, types = read_with_oiio(tmp_path / "half.exr")
    assert set(types.values()) == {"half"}
    empty = deepcut.read(balls).sample_counts() == 0
    assert empty.any() and np.all(planes["Z"][empty] == 1e4)


def test_every_other_call(low_res_left_view, tmp_path):
    balls, leaves, trunks = low_res_left_view
    images = [deepcut.read(p) for p in low_res_left_view]
    s = deepcut.files.cutout(balls, [leaves, trunks], tmp_path / "cut.exr", tmp_path / "cut-deep.exr", flat_type="float")
    want = deepcut.cutout(images[0], images[1:])
    assert_same_bits(deepcut.read_flat(tmp_path / "cut.exr").channel("A"), want.channel("A"))
    assert s.output_samples == deepcut.read(tmp_path / "cut-deep.exr").total_samples

    s = deepcut.files.compress(tmp_path / "cut-deep.exr", 1e-3, tmp_path / "small.exr")
    assert s.reduction.samples_out == s.output_samples <= s.reduction.samples_in == s.input_samples
    assert 0 <= s.reduction.max_error <= 1e-3
    assert deepcut.read(tmp_path / "small.exr").volume_model == "linear"

    s = deepcut.files.reduce(tmp_path / "cut-deep.exr", tmp_path / "reduced.exr", cull=1.0, consolidate=(1e-3, 0.01))
    assert len(s.steps) == 2 and s.steps[0].samples_in == s.input_samples
    assert s.reduction.samples_out == s.steps[-1].samples_out == s.output_samples

    deepcut.files.tidy(trunks, tmp_path / "tidy.exr")
    np.testing.assert_array_equal(deepcut.read(tmp_path / "tidy.exr").sample_counts(), deepcut.tidy(images[2]).sample_counts())

    s = deepcut.files.slice(balls, 0.0, 50.0, deep=tmp_path / "near.exr")
    assert s.output_samples == deepcut.slice(images[0], 0.0, 50.0).total_samples

    deepcut.files.flatten(balls, tmp_path / "balls-flat.exr")
    s = deepcut.files.recolour(balls, tmp_path / "balls-flat.exr", tmp_path / "recoloured.exr", match_alpha=True)
    assert s.count == 0

    s = deepcut.files.resize(balls, tmp_path / "half-size.exr", scale=0.5, filter="box")
    assert images[0].shape == (406, 764)
    assert deepcut.read(tmp_path / "half-size.exr").shape == (203, 382)
    assert s.input_samples == images[0].total_samples and s.clamp_error == 0
    with pytest.raises(TypeError):
        deepcut.files.resize(balls, tmp_path / "x.exr")

    deepcut.files.crop(balls, (10, 20, 109, 69), tmp_path / "crop.exr")
    cropped = deepcut.crop(images[0], (10, 20, 109, 69))
    np.testing.assert_array_equal(deepcut.read(tmp_path / "crop.exr").sample_counts(), cropped.sample_counts())

    deepcut.files.counts(tmp_path / "crop.exr", tmp_path / "counts.exr")
    # read_flat gives UINT channels as ids, exact
    counts = deepcut.read_flat(tmp_path / "counts.exr")
    assert counts.id_names == ["samples", "volumes"]
    np.testing.assert_array_equal(counts.ids("samples"), cropped.sample_counts())

    s = deepcut.files.shadow([balls, leaves], tmp_path / "shadow.exr", compress=1e-3)
    assert s.reduction.samples_out == s.output_samples > 0


def test_select_by_names_from_the_objectid_manifest(objectid_file, tmp_path):
    m = deepcut.Manifest.read(objectid_file)
    blobs = m.lookup("blob/*")
    s = deepcut.files.select(objectid_file, tmp_path / "blobs.exr", names=["blob/*"], flat_type="float")
    assert len(blobs) == 49  # entries matched: the manifest lists some ids twice
    assert s.count == len(set(blobs)) == 19  # the select counts each id once
    by_ids = deepcut.files.select(objectid_file, tmp_path / "by-ids.exr", ids=sorted(set(blobs)), flat_type="float")
    assert by_ids.count == 0
    for ch in ("R", "A"):
        assert_same_bits(deepcut.read_flat(tmp_path / "blobs.exr").channel(ch), deepcut.read_flat(tmp_path / "by-ids.exr").channel(ch), ch)


def test_the_objectid_manifest(objectid_file):
    oiio = pytest.importorskip("OpenImageIO", reason="reading the objectID attribute needs OpenImageIO's Python module")
    listed = oiio.ImageInput.open(str(objectid_file)).spec().getattribute("objectID")
    assert len(listed) == 100
    pairs = [(s.rsplit(",", 1)[0], int(s.rsplit(",", 1)[1])) for s in listed]

    with deepcut.Manifest.read(objectid_file) as m:
        (group,) = m.groups
        assert (group.encoding_scheme, group.hash_scheme, group.components, group.channels) == ("objectID", "none", "name", "")
        assert len(group.entries) == 100
        assert [(e.names, e.id) for e in group.entries] == pairs
        assert m.entries == list(group.entries)
        blobs = [i for name, i in pairs if name.startswith("blob/")]
        assert blobs and m.lookup("blob/*") == blobs
        assert m.lookup("*") == [i for _, i in pairs]
        assert m.lookup("no such object") == []
        assert m.lookup("blob/*", channel="id") == []  # the objectID group lists no channel
        with pytest.raises(deepcut.Error):
            m.group(1)
    with pytest.raises(deepcut.Error):
        len(m)  # freed
    with pytest.raises(deepcut.Error):
        deepcut.Manifest.read(objectid_file, part="no such part")


def test_a_file_without_manifests_has_no_groups(low_res_left_view):
    m = deepcut.Manifest.read(low_res_left_view[0], part=0)
    assert len(m) == 0 and m.groups == [] and m.lookup("*") == []
