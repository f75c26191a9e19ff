#!/usr/bin/python3
"""Whole-process comparison of the deepcut command with oiiotool (scripts/bench.sh): each
case runs both tools on the same files with the same thread count, writing to a temporary
folder, alternating which goes first, after one untimed warm-up run of each (which also puts
the inputs in the page cache). Per run: wall time from spawn to exit, the child's CPU time
(user + system) and peak resident set. Afterwards the two flat outputs are compared with
`oiiotool --diff` on R, G, B, A (and the deep outputs after flattening both with oiiotool),
and deepcut is run once more, untimed, with `--coincident ordered` to show how much of the
difference is the coincidence policy. Writes a JSON file that bench_composite reads
(--whole-process) into results.md.

    /usr/bin/python3 scripts/whole_process.py --deepcut BIN --data DIR --threads N \\
        --runs R --out whole_process.json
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


def cases(deepcut, oiiotool, data, threads):
    """(operation, {tool: command}, flat output, deep output or None, inputs) per case, the
    outputs named by {out}."""
    d = Path(data) / LOWRES
    balls, leaves, trunks = (str(d / f) for f in ("Balls.exr", "Leaves.exr", "Trunks.exr"))
    t = str(threads)
    return [
        (
            "merge, deep + flat outputs",
            {
                "deepcut": [deepcut, "merge", balls, leaves, trunks, "-o", "{out}/m.exr", "--flat", "{out}/f.exr",
                            "--threads", t],
                "oiiotool": [oiiotool, "--threads", t, balls, leaves, "--deepmerge", trunks, "--deepmerge",
                             "-o", "{out}/m.exr", "--flatten", "-o", "{out}/f.exr"],
            },
            "f.exr",
            "m.exr",
            "Balls+Leaves+Trunks",
        ),
        (
            "flatten",
            {
                "deepcut": [deepcut, "flatten", balls, "-o", "{out}/f.exr", "--threads", t],
                "oiiotool": [oiiotool, "--threads", t, balls, "--flatten", "-o", "{out}/f.exr"],
            },
            "f.exr",
            None,
            "Balls",
        ),
    ]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--deepcut", required=True)
    p.add_argument("--oiiotool", default="oiiotool")
    p.add_argument("--data", required=True)
    p.add_argument("--threads", type=int, required=True)
    p.add_argument("--runs", type=int, default=9)
    p.add_argument("--out", required=True)
    p.add_argument("--revision", default="", help="the deepcut checkout the command was built from")
    a = p.parse_args()

    result = {
        "threads": a.threads,
        "runs": a.runs,
        "deepcut_revision": a.revision,
        "oiiotool_version": subprocess.run([a.oiiotool, "--version"], capture_output=True, text=True).stdout.strip(),
        "cases": [],
    }
    with tempfile.TemporaryDirectory(prefix="deepcut-whole-") as tmp:
        for index, (op, commands, flat, deep, inputs) in enumerate(cases(a.deepcut, a.oiiotool, a.data, a.threads)):
            tools = list(commands)
            folders = {tool: Path(tmp) / f"{index}-{tool}" for tool in tools}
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
            entry["flat_difference"] = diff(a.oiiotool, folders["deepcut"] / flat, folders["oiiotool"] / flat)
            if deep:
                entry["deep_difference"] = diff(a.oiiotool, folders["deepcut"] / deep, folders["oiiotool"] / deep,
                                                flatten=True)
            ordered = Path(tmp) / f"{index}-deepcut-ordered"
            ordered.mkdir()
            timed([arg.replace(str(folders["deepcut"]), str(ordered)) for arg in cmd["deepcut"]]
                  + ["--coincident", "ordered"], log)
            entry["flat_difference_ordered"] = diff(a.oiiotool, ordered / flat, folders["oiiotool"] / flat)
            result["cases"].append(entry)
            dc = statistics.median(entry["tools"]["deepcut"]["wall_s"])
            oi = statistics.median(entry["tools"]["oiiotool"]["wall_s"])
            print(f"whole process, {op} ({inputs}): deepcut {dc * 1e3:.1f} ms, oiiotool {oi * 1e3:.1f} ms "
                  f"({oi / dc:.1f}x), flat outputs differ by at most {entry['flat_difference']['max']:.3g}",
                  file=sys.stderr)
    Path(a.out).write_text(json.dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    main()
