"""Every kind of file deepcut writes, read by other libraries sample for sample: deep scanline
and tiled parts in each of NONE, RLE and ZIPS, multipart deep and flat files, flat files with
UINT id channels, deep shadow maps, volumes, carried attributes (a part name, an idManifest, a
custom string); read by today's OpenEXR (3.5, the `openexr` wheel) and OpenImageIO (3.x, the
`openimageio` wheel) from a venv that pip makes (tool_venvs.py; skipped with pip's message
where it cannot), and by Debian's OpenImageIO 2.4 when its Python module is present, each
against what deepcut reads; then OpenEXR's own validator (`checkOpenEXRFile` with its core
checks, cpp_tests/exr_check.cpp) over every file.

OpenEXR 3.5's Python module refuses any file with a `deepImageState` attribute ("unsupported
attribute type"), files OpenEXR itself wrote included: deepcut writes none by default, and a
test here keeps it so.
"""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import deepcut
from conftest import data_dir
from tool_venvs import tool_venv

HERE = Path(__file__).resolve().parent
PEER_READ = HERE / "peer_read.py"
COMPRESSIONS = ("none", "rle", "zips")

# What 3.1's checkOpenEXRFile wrongly rejects: every deep tiled file, OpenEXR's own among them
# (its deep tile reading was fixed in 3.2 and 3.3: OpenEXR #1195, #1199, #2161).
OLD_CHECKER_REJECTS_DEEP_TILES = (3, 2)


def run(args):
    r = subprocess.run([str(a) for a in args], capture_output=True, text=True)
    assert r.returncode == 0, f"{args} exited {r.returncode}:\n{r.stdout}\n{r.stderr}"
    return r.stdout


class Written:
    """The files of one run: name -> (kind, parts, tiled), and where each flat part's
    reference is (a single-part file deepcut reads)."""

    def __init__(self, folder):
        self.folder = folder
        self.files = {}
        self.flat_reference = {}

    def add(self, name, kind, parts=1, tiled=False):
        self.files[name] = (kind, parts, tiled)
        return self.folder / name

    def path(self, name):
        return self.folder / name


def write_every_kind(cli, folder, peers_python):
    """Writes every kind of output with the command; returns its Written."""
    w = Written(folder)
    demo = folder / "demo"
    run([cli, "demo", "--out", demo, "--size", 48])
    scene = [demo / "surfaces.exr", demo / "particles.exr", demo / "fog.exr"]
    inputs = {"scene": scene}
    d = data_dir()
    ids = d / "openexr-test-images" / "42.deep.exr" if d else None
    if ids is not None and ids.is_file():
        # Id channels (modelid, materialid, particleid) and an idManifest, on a crop.
        crop = w.add("ids.exr", "deep")
        run([cli, "crop", ids, "-o", crop, "--window", "64x48+96+96"])
        inputs["ids"] = [crop]
    balls = d / "openexr-images" / "v2" / "LowResLeftView" / "Balls.exr" if d else None
    if balls is not None and balls.is_file():
        # A part name (rgba.left) and a custom string (owner), on a crop.
        crop = w.add("balls.exr", "deep")
        run([cli, "crop", balls, "-o", crop, "--window", "96x64+400+250"])
        inputs["balls"] = [crop]
    for key, files in inputs.items():
        for c in COMPRESSIONS:
            run([cli, "tidy", files[0], "-o", w.add(f"{key}-scan-{c}.exr", "deep"), "--compression", c])
            run([cli, "tidy", files[0], "-o", w.add(f"{key}-tile-{c}.exr", "deep", tiled=True),
                 "--compression", c, "--tiles", "16x8"])
    # Merges of volumes and points, deep and flat; odd tiles; a shadow map, plain and compressed.
    run([cli, "merge", *scene, "-o", w.add("merge.exr", "deep"), "--flat", w.add("merge-flat.exr", "flat")])
    run([cli, "merge", *scene, "-o", w.add("merge-tiles-7x5.exr", "deep", tiled=True), "--tiles", "7x5",
         "--compression", "rle"])
    run([cli, "shadow", *scene, "-o", w.add("shadow.exr", "deep")])
    run([cli, "shadow", *scene, "-o", w.add("shadow-compressed.exr", "deep"), "--tolerance", "0.01"])
    if "ids" in inputs:
        run([cli, "flatten", inputs["ids"][0], "-o", w.add("ids-flat.exr", "flat")])
    # A multipart input (a stereo pair of one deep part, written by OpenImageIO 3) gives
    # multipart outputs, deep (scanline and tiled) and flat.
    source = inputs.get("ids", scene)[0]
    stereo = folder / "stereo-input.exr"
    run([peers_python, "-c", STEREO, source, stereo])
    run([cli, "tidy", stereo, "-o", w.add("stereo.exr", "deep", parts=2)])
    run([cli, "tidy", stereo, "-o", w.add("stereo-tiles.exr", "deep", parts=2, tiled=True), "--tiles", "16x16"])
    run([cli, "flatten", stereo, "-o", w.add("stereo-flat.exr", "flat", parts=2)])
    for k, view in enumerate(("left", "right")):
        one = folder / f"stereo-flat-{view}.exr"
        run([cli, "flatten", stereo, "--part", view, "-o", one])
        w.flat_reference[("stereo-flat.exr", k)] = one
    return w


# Writes argv[1] again as a two-part file (parts "left" and "right") with OpenImageIO.
STEREO = """
import sys, OpenImageIO as oiio
src, dst = sys.argv[1], sys.argv[2]
buf = oiio.ImageBuf(src)
assert buf.read(force=True), buf.geterror()
specs = []
for view in ("left", "right"):
    s = oiio.ImageSpec(buf.spec())
    s.attribute("name", view)
    s.attribute("view", view)
    specs.append(s)
out = oiio.ImageOutput.create(dst)
assert out.open(dst, specs), out.geterror()
for k, s in enumerate(specs):
    assert k == 0 or out.open(dst, s, "AppendSubimage"), out.geterror()
    assert out.write_deep_image(buf.deepdata()), out.geterror()
out.close()
"""

TYPE_NAMES = {np.dtype(np.float16): "half", np.dtype(np.float32): "float", np.dtype(np.uint32): "uint"}


def reference(w, name, k):
    """What deepcut reads of part k of file `name`: (kind, types, counts, channels)."""
    kind, _, _ = w.files[name]
    if kind == "deep":
        img = deepcut.read(w.path(name), part=k)
        types = sorted(f"{n}:{TYPE_NAMES[np.dtype(t)]}" for n, t in img.channel_types.items())
        channels = {n: img.channel(n, dtype=np.uint32 if np.dtype(t) == np.uint32 else np.float32)
                    for n, t in img.channel_types.items()}
        return kind, types, img.sample_counts(), channels
    flat = deepcut.read_flat(w.flat_reference.get((name, k), w.path(name)))
    channels = dict(flat.channels())
    channels.update({n: flat.ids(n) for n in flat.id_names})
    return kind, None, None, channels


def same(a, b):
    """Equal bit for bit (float32 compared as bits: -0 and NaN payloads count)."""
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape or a.dtype != b.dtype:
        return False
    if a.dtype == np.float32:
        return np.array_equal(a.view(np.uint32), b.view(np.uint32))
    return np.array_equal(a, b)


def compare(w, got, reader):
    """Every part of every file as deepcut reads it; returns the samples compared."""
    samples = 0
    for name, (kind, parts, _) in w.files.items():
        path = str(w.path(name))
        assert f"{path}|error" not in got, f"{reader} refuses {name}: {got[f'{path}|error']}"
        assert f"{path}|{parts}|kind" not in got, f"{reader} finds more than {parts} parts in {name}"
        for k in range(parts):
            key = f"{path}|{k}|"
            assert str(got[key + "kind"]) == kind, f"{reader}: {name} part {k}"
            _, types, counts, channels = reference(w, name, k)
            names = sorted(c[len(key):] for c in got.files if c.startswith(key)
                           and c[len(key):] not in ("kind", "name", "counts", "types"))
            assert names == sorted(channels), f"{reader}: {name} part {k}: channels {names}"
            if kind == "deep":
                theirs = list(got[key + "types"])
                if counts.sum() == 0:  # no sample to tell a type by
                    theirs = [t if not t.endswith(":?") else r for t, r in zip(theirs, types)]
                assert theirs == types, f"{reader}: {name} part {k}: types"
                assert same(got[key + "counts"], counts), f"{reader}: {name} part {k}: sample counts"
            for n, values in channels.items():
                assert same(got[key + n], values), f"{reader}: {name} part {k}: channel {n} differs"
                samples += values.size
    return samples


@pytest.fixture(scope="module")
def written(tmp_path_factory, cli):
    bin_dir = tool_venv("peers")
    folder = tmp_path_factory.mktemp("kinds")
    return write_every_kind(cli, folder, bin_dir / "python"), bin_dir


def read_with(python, reader, w, tmp):
    target = tmp / f"{reader}.npz"
    run([python, PEER_READ, reader, target, *[w.path(n) for n in w.files]])
    got = np.load(target)
    return got, str(got["version"])


def test_default_outputs_have_no_deep_image_state(written):
    w, _ = written
    for name in w.files:
        assert b"deepImageState\0" not in w.path(name).read_bytes(), name


@pytest.mark.parametrize("reader", ["openexr", "oiio"])
def test_todays_readers_read_every_kind_sample_for_sample(written, reader, tmp_path):
    w, bin_dir = written
    got, version = read_with(bin_dir / "python", reader, w, tmp_path)
    samples = compare(w, got, reader)
    print(f"[figures] {version}: {len(w.files)} files deepcut wrote read sample for sample, "
          f"{samples} values compared")


def test_debians_openimageio_reads_every_kind_sample_for_sample(written, tmp_path):
    w, _ = written
    probe = subprocess.run([sys.executable, "-c", "import OpenImageIO"], capture_output=True)
    if probe.returncode != 0:
        pytest.skip("no OpenImageIO Python module beside deepcut (Debian: python3-openimageio)")
    got, version = read_with(sys.executable, "oiio", w, tmp_path)
    samples = compare(w, got, "oiio")
    print(f"[figures] {version}: {len(w.files)} files read sample for sample, {samples} values compared")


def test_a_recorded_state_is_what_openexr_3_5_refuses(written, cli, tmp_path):
    # The reason for the default: the same file with the state recorded (as deepcut's stream
    # writer still can, on request) is refused by OpenEXR 3.5's Python module.
    w, bin_dir = written
    stated = tmp_path / "stated.exr"
    deepcut.files.tidy(w.path("merge.exr"), stated, record_state=True)
    assert b"deepImageState\0" in stated.read_bytes()
    r = subprocess.run([bin_dir / "python", "-c", "import OpenEXR, sys; OpenEXR.File(sys.argv[1])", stated],
                       capture_output=True, text=True)
    if r.returncode == 0:
        pytest.fail("OpenEXR's Python module now reads deepImageState: the default may be revisited")
    assert "deepImageState" in r.stderr, r.stderr


def checker():
    path = os.environ.get("DEEPCUT_EXR_CHECK")
    if not path or not Path(path).is_file():
        pytest.skip("DEEPCUT_EXR_CHECK (cpp_tests' deepcut_exr_check, built by CMake) is not set")
    return path


def test_openexrs_validator_accepts_every_kind(written, tmp_path):
    w, _ = written
    check = checker()
    files = [w.path(n) for n in w.files]
    # Deep tiled files OpenEXR itself wrote (through Debian's OpenImageIO), for the checker's
    # verdict on deep tiles.
    theirs = tmp_path / "openexr-written-tiles.exr"
    oiiotool = shutil.which("oiiotool")
    if oiiotool:
        run([oiiotool, w.path("merge.exr"), "--tile", "16", "8", "-o", theirs])
        files.append(theirs)
    r = subprocess.run([check, *files], capture_output=True, text=True)
    lines = r.stdout.splitlines()
    version = tuple(int(v) for v in re.search(r"OpenEXR (\d+)\.(\d+)", lines[0]).groups())
    verdict = dict(line.rsplit(": ", 1) for line in lines[1:])
    tiled = {str(w.path(n)) for n, (_, _, t) in w.files.items() if t} | ({str(theirs)} if oiiotool else set())
    rejected = {p for p, v in verdict.items() if v != "ok"}
    if version < OLD_CHECKER_REJECTS_DEEP_TILES:
        # 3.1's checker rejects every deep tiled file, OpenEXR's own too: nothing else.
        assert rejected <= tiled, f"rejected: {sorted(rejected - tiled)}"
        if oiiotool:
            assert str(theirs) in rejected, "3.1's checker accepts OpenEXR's deep tiles now"
        note = (f"{len(rejected)} deep tiled rejected as OpenEXR's own deep tiles are (a bug of "
                f"{version[0]}.{version[1]}'s checker, fixed in 3.2-3.3)")
    else:
        assert not rejected, f"rejected: {sorted(rejected)}"
        note = "none rejected"
    print(f"[figures] checkOpenEXRFile ({lines[0].split()[-1]}, core checks): {len(verdict)} files, {note}")
