#!/usr/bin/python3
"""Plots of bench_composite's results.json (scripts/bench.sh):

  time_vs_spp_<W>x<H>.png  time per pixel against samples per pixel, log-log, one panel per
                           operation, one line per tool and scene kind (crops are comparable
                           because the time is per pixel);
  error_vs_time.png        the sweeps: max error of the flat result against the oracle
                           against the time of reduction + flatten, one panel per scene.

    /usr/bin/python3 scripts/plot_bench.py bench/results
"""
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

TOOL_COLOURS = {"deepcut": "tab:blue", "OpenImageIO": "tab:orange", "OpenEXR": "tab:green"}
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


def error_vs_time(rows, out):
    sweep = [r for r in rows if r["group"] == "sweep" and r["run"] and r["time_s"] is not None]
    scenes = list(dict.fromkeys(r["scene"] for r in sweep))
    if not scenes:
        return []
    fig, axes = plt.subplots(1, len(scenes), figsize=(5.5 * len(scenes), 4.5), squeeze=False)
    for ax, scene in zip(axes[0], scenes):
        ops = list(dict.fromkeys(r["op"] for r in sweep if r["scene"] == scene))
        for i, op in enumerate(ops):
            pts = [((r["reduce_s"] or 0) + r["time_s"], max(r["max_error"], ERROR_FLOOR), r["parameter"])
                   for r in sweep if r["scene"] == scene and r["op"] == op]
            xs, ys, params = zip(*pts)
            marker = "*" if op == "none" else "os^D"[i % 4]
            ax.scatter([x * 1e3 for x in xs], ys, marker=marker, s=60 if op == "none" else 28,
                       label=op.split(" (")[0] if op != "none" else "flatten alone (exact)")
            for x, y, p in zip(xs, ys, params):
                if p is not None:
                    ax.annotate(f"{p:g}", (x * 1e3, y), fontsize=6, xytext=(3, 2), textcoords="offset points")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(scene, fontsize=9)
        ax.set_xlabel("reduction + flatten time (ms, medians)")
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].set_ylabel(f"max error against the oracle (floor {ERROR_FLOOR:g})")
    axes[0][-1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "error_vs_time.png", dpi=110)
    plt.close(fig)
    return ["error_vs_time.png"]


def main():
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "bench/results")
    rows = json.loads((out / "results.json").read_text())["rows"]
    written = time_vs_spp(rows, out) + error_vs_time(rows, out)
    print("plots: " + ", ".join(str(out / w) for w in written), file=sys.stderr)


if __name__ == "__main__":
    main()
