"""The farm job files of farm/ on the farm engines' own tools, installed from PyPI into a venv
(tool_venvs.py): the Open Job Description template checked by `openjd check` and run by
`openjd run`, the OpenCue PyOutline script's job spec read back and its command run chunk by
chunk as Cuebot would give it out; every output byte for byte that of one direct `deepcut ...
--frames` run over the whole shot. PyOutline's own local execution needs wrapper scripts that
its pip package does not install, so it is not used.
"""

import filecmp
import re
import shlex
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from tool_venvs import ROOT, tool_venv

TEMPLATE = ROOT / "farm" / "deep_comp.yaml"
PYOUTLINE = ROOT / "farm" / "opencue_deep_comp.py"
FRAMES = range(1, 13)  # 12 frames
CHUNK = 4


def run(args, **kw):
    r = subprocess.run([str(a) for a in args], capture_output=True, text=True, **kw)
    assert r.returncode == 0, f"{args} exited {r.returncode}:\n{r.stdout}\n{r.stderr}"
    return r.stdout


def make_shot(cli, folder, frames):
    """A shot of small deep frames: the demo scene's surfaces and particles, each frame a crop
    of them one pixel further on (beauty.%04d.exr and fx.%04d.exr)."""
    demo = folder / "demo"
    run([cli, "demo", "--out", demo, "--size", 40])
    for f in frames:
        window = f"24x20+{f}+{f // 2}"
        run([cli, "crop", demo / "surfaces.exr", "-o", folder / f"beauty.{f:04d}.exr", "--window", window])
        run([cli, "crop", demo / "particles.exr", "-o", folder / f"fx.{f:04d}.exr", "--window", window])


@pytest.fixture(scope="module")
def shot(tmp_path_factory, cli):
    folder = tmp_path_factory.mktemp("shot")
    make_shot(cli, folder, FRAMES)
    direct = folder / "direct"
    direct.mkdir()
    out = run([cli, "merge", folder / "beauty.%04d.exr", folder / "fx.#.exr", "-o", direct / "comp.#.exr",
               "--flat", direct / "flat.#.exr", "--frames", f"{FRAMES[0]}-{FRAMES[-1]}"])
    assert f"{len(FRAMES)} done" in out, out
    return cli, folder, direct


def same_outputs(direct, other):
    """Every output of the direct run is in `other` with the same bytes, and nothing else is."""
    names = sorted(p.name for p in direct.iterdir())
    assert len(names) == 2 * len(FRAMES)
    assert sorted(p.name for p in other.iterdir()) == names
    for n in names:
        assert filecmp.cmp(direct / n, other / n, shallow=False), n
    return sum((direct / n).stat().st_size for n in names)


def test_open_job_description_template_checks_and_runs_in_chunks(shot):
    cli, folder, direct = shot
    bin_dir = tool_venv("farm")
    openjd = bin_dir / "openjd"
    assert "passes validation" in run([openjd, "check", TEMPLATE])
    out = folder / "openjd"
    out.mkdir()
    params = {
        "Deepcut": cli,
        "Inputs": f"{folder / 'beauty.%04d.exr'} {folder / 'fx.#.exr'}",
        "Output": out / "comp.#.exr",
        "Flat": out / "flat.#.exr",
        "Frames": f"{FRAMES[0]}-{FRAMES[-1]}",
        "ChunkSize": CHUNK,
        "Threads": 2,
    }
    args = [openjd, "run", TEMPLATE, "--step", "Comp"]
    for k, v in params.items():
        args += ["-p", f"{k}={v}"]
    log = run(args)
    # One task per chunk of 4 contiguous frames, each given to --frames as first-last.
    chunks = re.findall(r"--frames (\d+-\d+)", log)
    assert chunks == ["1-4", "5-8", "9-12"], log
    assert log.count("shot: 4 frames, 4 done") == 3, log
    bytes_compared = same_outputs(direct, out)
    # A second run of the job (a requeue) skips every frame and changes nothing.
    log = run(args)
    assert log.count("4 skipped") == 3, log
    same_outputs(direct, out)
    print(f"[figures] openjd run: {len(FRAMES)} frames in chunks of {CHUNK}, {bytes_compared} bytes "
          "compared with one direct run")


def test_opencue_job_spec_holds_the_layer_and_its_command_runs_chunk_by_chunk(shot):
    cli, folder, direct = shot
    bin_dir = tool_venv("farm")
    out = folder / "opencue"
    out.mkdir()
    spec = folder / "job.xml"
    run([bin_dir / "python", PYOUTLINE, "--inputs", folder / "beauty.%04d.exr", folder / "fx.#.exr",
         "--output", out / "comp.#.exr", "--flat", out / "flat.#.exr",
         "--frames", f"{FRAMES[0]}-{FRAMES[-1]}", "--chunk", CHUNK, "--threads", 2, "--retries", 4,
         "--deepcut", cli, "--show", "testing", "--shot", "sh010", "--user", "render",
         "--serialize", spec])
    root = ET.parse(spec).getroot()
    assert root.findtext("show") == "testing" and root.findtext("shot") == "sh010"
    job = root.find("job")
    assert job.get("name") == "sh010-deep-merge"
    assert job.findtext("maxretries") == "4"
    layers = job.findall("layers/layer")
    assert [layer.get("name") for layer in layers] == ["comp"]
    layer = layers[0]
    assert layer.findtext("range") == f"{FRAMES[0]}-{FRAMES[-1]}"
    assert layer.findtext("chunk") == str(CHUNK)
    cmd = layer.findtext("cmd")
    words = shlex.split(cmd)
    assert words[:2] == [cli, "merge"], cmd
    assert words[words.index("--frames") + 1] == "#FRAMESPEC#", cmd
    assert "--skip-existing" in words and words[words.index("--threads") + 1] == "2", cmd
    # Cuebot's dispatch: one frame of the layer per chunk, #FRAMESPEC# its frames, the command
    # run by a shell.
    first, last = FRAMES[0], FRAMES[-1]
    for start in range(first, last + 1, CHUNK):
        frames = f"{start}-{min(start + CHUNK - 1, last)}"
        log = run(["/bin/sh", "-c", cmd.replace("#FRAMESPEC#", frames)])
        assert "4 done" in log, log
    bytes_compared = same_outputs(direct, out)
    print(f"[figures] opencue spec: {len(FRAMES)} frames in chunks of {CHUNK}, {bytes_compared} bytes "
          "compared with one direct run (PyOutline's local execution is unavailable: its wrappers are "
          "not in the pip package)")


def test_farm_files_are_where_the_docs_say():
    docs = (ROOT / "docs" / "cli.md").read_text()
    assert "farm/deep_comp.yaml" in docs and "farm/opencue_deep_comp.py" in docs
    assert Path(TEMPLATE).is_file() and Path(PYOUTLINE).is_file()
