#!/usr/bin/python3
"""Plots of bench_composite's results.json (scripts/bench.sh):

  time_vs_spp_<W>x<H>.png  time per pixel against samples per pixel, log-log, one panel per
                           operation, one line per tool and scene kind (crops are comparable
                           because the time is per pixel);
  peers_time_vs_difference.png
                           whole processes: every oiiotool measured (Debian's and today's)
                           beside deepcut, time against their flat output's distance from
                           deepcut's;
  error_vs_time.png        the sweeps: max error of the flat result against the oracle
                           against the time of reduction + flatten (top) and of the
                           flatten of the reduced image alone (bottom), one column per
                           scene, with every tool's flatten (and merge+flatten) of the
                           unreduced input on the same axes.

    /usr/bin/python3 scripts/plot_bench.py bench/results
"""
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

TOOL_COLOURS = {"deepcut": "tab:blue", "OpenImageIO": "tab:orange", "OpenEXR": "tab:green"}
# Reductions in colours no tool uses, so that a reduction's points never read as a peer's.
REDUCTION_COLOURS = ["tab:purple", "tab:brown", "tab:olive", "tab:red", "tab:pink", "tab:cyan"]
KIND_STYLES = {"points": "-", "interleaved volumes": "--", "overlapping volumes": ":"}
KIND_MARKERS = {"points": "o", "interleaved volumes": "s", "overlapping volumes": "^"}
OPS = ["merge (deep)", "merge+flatten", "flatten"]
ERROR_FLOOR = 1e-9  # errors below are drawn at the floor (a log axis has no 0)


def time_vs_spp(rows, out):
    synthetic = [r for r in rows if r["group"] == "synthetic" and r["run"] and r["time_s"]]
    sizes = sorted({(r["width"], r["height"]) for r in synthetic})
    written = []
    for width, height in sizes:
        fig, axes = plt.subplots(1, len(OPS), figsize=(5 * len(OPS), 4.2), sharey=True)
        for ax, op in zip(axes, OPS):
            for tool, colour in TOOL_COLOURS.items():
                for kind, style in KIND_STYLES.items():
                    pts = sorted(
                        (r["spp"], r["time_s"] / r["pixels"] * 1e6)
                        for r in synthetic
                        if (r["width"], r["height"]) == (width, height)
                        and r["op"] == op and r["tool"] == tool and r["kind"] == kind and r["pixels"]
                    )
                    if pts:
                        ax.plot(*zip(*pts), style, color=colour, marker=KIND_MARKERS[kind], markersize=4,
                                label=f"{tool}, {kind}")
            ax.set_xscale("log", base=2)
            ax.set_yscale("log")
            ax.set_title(f"{op}, {width}×{height}")
            ax.set_xlabel("samples per pixel per input")
            ax.grid(True, which="both", alpha=0.3)
        axes[0].set_ylabel("time per pixel (µs, median)")
        axes[-1].legend(fontsize=7, loc="upper left")
        fig.tight_layout()
        name = f"time_vs_spp_{width}x{height}.png"
        fig.savefig(out / name, dpi=110)
        plt.close(fig)
        written.append(name)
    return written


def tool_of(row):
    """The tool without its coincidence policy: "deepcut (symmetric)" -> "deepcut"."""
    return row["tool"].split(" (")[0]


def error_vs_time(rows, out):
    """Two rows of panels, one column per scene. Top: a reduction's own time plus one flatten
    of its result (what a flat result costs once). Bottom: the flatten of the reduced image
    alone (what every later flatten costs). Both show every tool's flatten (and merge+flatten)
    of the unreduced input at its time, and deepcut's exact flatten."""
    sweep = [r for r in rows if r["group"] == "sweep" and r["run"] and r["time_s"] is not None]
    scenes = list(dict.fromkeys(r["scene"] for r in sweep))
    if not scenes:
        return []
    fig, axes = plt.subplots(2, len(scenes), figsize=(5.5 * len(scenes), 9), squeeze=False)
    for col, scene in enumerate(scenes):
        here = [r for r in sweep if r["scene"] == scene]
        reductions = list(dict.fromkeys(r["op"] for r in here if r["reduce_s"] is not None))
        # deepcut (ordered) duplicates deepcut (symmetric) here; the tables keep both.
        plain = [r for r in here if r["reduce_s"] is None and r["tool"] != "deepcut (ordered)"]
        for row, with_reduction in ((0, True), (1, False)):
            ax = axes[row][col]
            for i, op in enumerate(reductions):
                pts = [(((r["reduce_s"] if with_reduction else 0) + r["time_s"]) * 1e3,
                        max(r["max_error"], ERROR_FLOOR), r["parameter"])
                       for r in here if r["op"] == op and r["reduce_s"] is not None]
                xs, ys, params = zip(*pts)
                ax.scatter(xs, ys, marker="os^D"[i % 4], s=28, color=REDUCTION_COLOURS[i % len(REDUCTION_COLOURS)],
                           label=op.split(" (")[0])
                for x, y, p in zip(xs, ys, params):
                    ax.annotate(f"{p:g}", (x, y), fontsize=6, xytext=(3, 2), textcoords="offset points")
            for r in plain:
                tool = tool_of(r)
                merge = r["op"] != "flatten"
                exact = tool == "deepcut" and not merge
                label = f"{tool} {r['op']}" + (" (exact, unreduced)" if exact else " (unreduced)")
                ax.scatter([r["time_s"] * 1e3], [max(r["max_error"], ERROR_FLOOR)], marker="P" if merge else "*",
                           s=110 if exact else 80, color=TOOL_COLOURS.get(tool, "black"), edgecolors="black",
                           linewidths=0.5, label=label, zorder=3)
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_title(scene, fontsize=9)
            ax.set_xlabel("reduction + one flatten (ms, medians)" if with_reduction
                          else "flatten of the reduced image (ms, medians)")
            ax.grid(True, which="both", alpha=0.3)
        axes[0][col].legend(fontsize=6)
    for row in axes:
        row[0].set_ylabel(f"max error against the oracle (floor {ERROR_FLOOR:g})")
    fig.tight_layout()
    fig.savefig(out / "error_vs_time.png", dpi=110)
    plt.close(fig)
    return ["error_vs_time.png"]


def peers_time_vs_difference(out):
    """Whole processes of today's and Debian's oiiotool beside deepcut (whole_process.json):
    per case, each tool's median time against how far its flat output is from deepcut's."""
    path = out / "whole_process.json"
    if not path.exists():
        return []
    j = json.loads(path.read_text())
    cases = j["cases"]
    fig, axes = plt.subplots(1, len(cases), figsize=(4.6 * len(cases), 4.0))
    for ax, case in zip(axes if len(cases) > 1 else [axes], cases):
        for k, (tool, t) in enumerate(case["tools"].items()):
            time_ms = sorted(t["wall_s"])[len(t["wall_s"]) // 2] * 1e3
            difference = t.get("flat_difference", {}).get("max", 0.0) if tool != "deepcut" else 0.0
            colour = TOOL_COLOURS["deepcut"] if tool == "deepcut" else ["tab:orange", "tab:red", "tab:brown"][k % 3]
            ax.scatter([time_ms], [max(difference, ERROR_FLOOR)], s=90, color=colour, edgecolors="black",
                       linewidths=0.5, label=tool, zorder=3)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(f"{case['op']} ({case['inputs']})", fontsize=9)
        ax.set_xlabel("whole process (ms, median)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    (axes[0] if len(cases) > 1 else axes).set_ylabel(f"max |flat - deepcut's| (floor {ERROR_FLOOR:g})")
    fig.tight_layout()
    fig.savefig(out / "peers_time_vs_difference.png", dpi=110)
    plt.close(fig)
    return ["peers_time_vs_difference.png"]


def main():
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "bench/results")
    rows = json.loads((out / "results.json").read_text())["rows"]
    written = time_vs_spp(rows, out) + error_vs_time(rows, out) + peers_time_vs_difference(out)
    print("plots: " + ", ".join(str(out / w) for w in written), file=sys.stderr)


if __name__ == "__main__":
    main()
