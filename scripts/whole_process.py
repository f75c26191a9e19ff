#!/usr/bin/python3
"""Whole-process comparison of the deepcut command with oiiotool, one release or several
(scripts/bench.sh gives Debian's 2.4 and the 3.x of the `openimageio` wheel): each case runs
every tool on the same files with the same thread count, writing to a temporary folder,
alternating the order, after one untimed warm-up run of each (which also puts the inputs in
the page cache). Cases: the LowRes merge to deep and flat outputs, the flatten of Balls, the
flatten of a sparse 1920x1080 frame (Trunks cropped into it). Per run: wall time from spawn
to exit, the child's CPU time (user + system) and peak resident set. Afterwards each tool's
flat output is compared with deepcut's by `oiiotool --diff` on R, G, B, A (the deep outputs
after flattening both), and deepcut is run once more, untimed, with `--coincident ordered`
to show how much of the difference is the coincidence policy. Writes a JSON file that
bench_composite reads (--whole-process) into results.md.

    /usr/bin/python3 scripts/whole_process.py --deepcut BIN --data DIR --threads N \\
        --runs R --out whole_process.json [--oiiotool PATH ...]
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

LOWRES = "openexr-images/v2/LowResLeftView"


def timed(cmd, log):
    """Runs cmd with stdout and stderr to `log`; returns (wall s, CPU s, peak RSS bytes)."""
    with open(log, "wb") as out:
        actions = [(os.POSIX_SPAWN_DUP2, out.fileno(), 1), (os.POSIX_SPAWN_DUP2, out.fileno(), 2)]
        start = time.perf_counter()
        pid = os.posix_spawnp(cmd[0], cmd, os.environ, file_actions=actions)
        _, status, usage = os.wait4(pid, 0)
        wall = time.perf_counter() - start
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"whole_process: {' '.join(cmd)} failed:\n{Path(log).read_text(errors='replace')}")
    return wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss * 1024


def diff(oiiotool, a, b, flatten=False):
    """oiiotool --diff of R, G, B, A of two images (flattened first when deep)."""
    def image(path):
        return [str(path)] + (["--flatten"] if flatten else []) + ["--ch", "R,G,B,A"]
    cmd = [oiiotool] + image(a) + image(b) + ["--diff"]
    text = subprocess.run(cmd, capture_output=True, text=True).stdout  # status 1 when they differ
    found = re.search(r"Max error\s*=\s*([0-9.eE+-]+|inf|nan)", text)
    over = re.search(r"(\d+) pixels \(([0-9.eE+-]+)%\) over ([0-9.eE+-]+)", text)
    if not found:
        if re.search(r"PASS", text):
            return {"max": 0.0, "pixels_over": 0, "threshold": 1e-6, "report": text.strip()}
        sys.exit(f"whole_process: cannot read the difference from {' '.join(cmd)}:\n{text}")
    return {
        "max": float(found.group(1)),
        "pixels_over": int(over.group(1)) if over else 0,
        "threshold": float(over.group(3)) if over else 1e-6,
        "report": text.strip(),
    }


def cases(deepcut, oiiotools, data, threads, sparse):
    """(operation, {tool: command}, flat output, deep output or None, inputs) per case, the
    outputs named by {out}; `oiiotools` maps each oiiotool's name to its path, `sparse` is the
    sparse full-resolution frame."""
    d = Path(data) / LOWRES
    balls, leaves, trunks = (str(d / f) for f in ("Balls.exr", "Leaves.exr", "Trunks.exr"))
    t = str(threads)

    def each(args):
        return {name: [path, "--threads", t] + args for name, path in oiiotools.items()}

    return [
        (
            "merge, deep + flat outputs",
            {
                "deepcut": [deepcut, "merge", balls, leaves, trunks, "-o", "{out}/m.exr", "--flat", "{out}/f.exr",
                            "--threads", t],
                **each([balls, leaves, "--deepmerge", trunks, "--deepmerge", "-o", "{out}/m.exr", "--flatten",
                        "-o", "{out}/f.exr"]),
            },
            "f.exr",
            "m.exr",
            "Balls+Leaves+Trunks",
        ),
        (
            "flatten",
            {
                "deepcut": [deepcut, "flatten", balls, "-o", "{out}/f.exr", "--threads", t],
                **each([balls, "--flatten", "-o", "{out}/f.exr"]),
            },
            "f.exr",
            None,
            "Balls",
        ),
        (
            "flatten, sparse 1920x1080 frame",
            {
                "deepcut": [deepcut, "flatten", sparse, "-o", "{out}/f.exr", "--threads", t],
                **each([sparse, "--flatten", "-o", "{out}/f.exr"]),
            },
            "f.exr",
            None,
            "Trunks in a 1920x1080 frame",
        ),
    ]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--deepcut", required=True)
    p.add_argument("--oiiotool", action="append",
                   help="an oiiotool to measure (repeatable; default: the one on PATH)")
    p.add_argument("--data", required=True)
    p.add_argument("--threads", type=int, required=True)
    p.add_argument("--runs", type=int, default=9)
    p.add_argument("--out", required=True)
    p.add_argument("--revision", default="", help="the deepcut checkout the command was built from")
    a = p.parse_args()
    version = lambda tool: subprocess.run([tool, "--version"], capture_output=True, text=True).stdout.strip()
    oiiotools = {f"oiiotool {version(path)}": path for path in (a.oiiotool or ["oiiotool"])}
    reference = next(iter(oiiotools.values()))  # the tool that compares the outputs

    result = {
        "threads": a.threads,
        "runs": a.runs,
        "deepcut_revision": a.revision,
        "oiiotool_versions": list(oiiotools),
        "cases": [],
    }
    with tempfile.TemporaryDirectory(prefix="deepcut-whole-") as tmp:
        sparse = str(Path(tmp) / "sparse_trunks.exr")
        subprocess.run([a.deepcut, "crop", str(Path(a.data) / LOWRES / "Trunks.exr"), "--window", "1920x1080-448-252",
                        "-o", sparse, "-q"], check=True)
        for index, (op, commands, flat, deep, inputs) in enumerate(cases(a.deepcut, oiiotools, a.data, a.threads,
                                                                         sparse)):
            tools = list(commands)
            folders = {tool: Path(tmp) / f"{index}-{tool.replace(' ', '-')}" for tool in tools}
            for f in folders.values():
                f.mkdir()
            cmd = {tool: [arg.replace("{out}", str(folders[tool])) for arg in commands[tool]] for tool in tools}
            log = Path(tmp) / "log.txt"
            for tool in tools:  # warm-up
                timed(cmd[tool], log)
            runs = {tool: [] for tool in tools}
            for i in range(a.runs):
                for tool in tools if i % 2 == 0 else reversed(tools):
                    runs[tool].append(timed(cmd[tool], log))
            entry = {"op": op, "inputs": inputs, "tools": {}}
            for tool in tools:
                walls, cpus, rss = zip(*runs[tool])
                outputs = sorted(p for p in folders[tool].iterdir())
                entry["tools"][tool] = {
                    # As a user would type it: the tool's name, the inputs' names, the outputs in {out}.
                    "command": " ".join([Path(commands[tool][0]).name] + commands[tool][1:])
                    .replace(str(Path(a.data) / LOWRES) + "/", ""),
                    "wall_s": list(walls),
                    "cpu_s": list(cpus),
                    "max_rss_bytes": list(rss),
                    "output_bytes": {p.name: p.stat().st_size for p in outputs},
                }
            ordered = Path(tmp) / f"{index}-deepcut-ordered"
            ordered.mkdir()
            timed([arg.replace(str(folders["deepcut"]), str(ordered)) for arg in cmd["deepcut"]]
                  + ["--coincident", "ordered"], log)
            dc = statistics.median(entry["tools"]["deepcut"]["wall_s"])
            for tool in oiiotools:
                t = entry["tools"][tool]
                t["flat_difference"] = diff(reference, folders["deepcut"] / flat, folders[tool] / flat)
                if deep:
                    t["deep_difference"] = diff(reference, folders["deepcut"] / deep, folders[tool] / deep,
                                                flatten=True)
                t["flat_difference_ordered"] = diff(reference, ordered / flat, folders[tool] / flat)
                oi = statistics.median(t["wall_s"])
                print(f"whole process, {op} ({inputs}): deepcut {dc * 1e3:.1f} ms, {tool} {oi * 1e3:.1f} ms "
                      f"({oi / dc:.1f}x), flat outputs differ by at most {t['flat_difference']['max']:.3g}",
                      file=sys.stderr)
            result["cases"].append(entry)
    Path(a.out).write_text(json.dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    main()
