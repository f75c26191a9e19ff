"""python -m deepcut.conformance [--impl deepcut|openimageio|openexr|COMMAND] [--cases FILTER]

Checks an implementation against deepcut's conformance vectors and prints a Markdown table:
per case, deepcut's largest relative error on its double path, deepcut's and the
implementation's largest |error| over the expected channels of their float results, and the
verdict against the case's bound (widened by f32 rounding). Exit status: 0 when every case
the implementation ran is within its bound, 1 when some are not, 2 when it could not be run
at all.
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import sys
from typing import Dict, List, Optional

from . import Case, NotApplicable, default_path, load, score
from .impls import (
    OPENEXR_UNAVAILABLE,
    Command,
    openexr_adaptor,
    openimageio_available,
    openimageio_op,
    run_deepcut,
    run_openimageio,
)

# The case any compositor gets exact to float rounding: an implementation off there means the
# adaptor, not the compositor, is broken.
BASIC = ("single_point",)


def _show(e: Optional[float]) -> str:
    return "n/a" if e is None else f"{e:.2e}"


def _select(cases: List[Case], pattern: Optional[str]) -> List[Case]:
    if not pattern:
        return cases
    glob = pattern if any(ch in pattern for ch in "*?[") else f"*{pattern}*"
    return [c for c in cases if fnmatch.fnmatchcase(c.name, glob)]


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m deepcut.conformance", description=__doc__.split("\n\n")[1])
    parser.add_argument(
        "--impl",
        default="deepcut",
        help="deepcut, openimageio, openexr, or a command line reading a case on stdin and "
        "writing its flat values on stdout (see the vectors' README)",
    )
    parser.add_argument("--cases", help="only cases whose name matches (a substring or a glob)")
    parser.add_argument("--vectors", help="the vectors file (default: %(default)s)", default=None)
    parser.add_argument("--json", dest="json_out", help="also write every row as JSON to this file")
    parser.add_argument("--label", help="the implementation's name in the table (default: from --impl)")
    args = parser.parse_args(argv)

    try:
        cases = _select(load(args.vectors or default_path()), args.cases)
    except (OSError, ValueError, KeyError) as e:
        print(f"deepcut.conformance: cannot read the vectors: {e}", file=sys.stderr)
        return 2
    if not cases:
        print(f"deepcut.conformance: no case matches {args.cases!r}", file=sys.stderr)
        return 2

    impl_name = args.impl
    impl = None
    if impl_name == "deepcut":
        label = "deepcut"
    elif impl_name == "openimageio":
        label = "OpenImageIO"
        why = openimageio_available()
        if why:
            print(f"deepcut.conformance: {why}", file=sys.stderr)
            return 2
        impl = run_openimageio
    elif impl_name == "openexr":
        label = "OpenEXR"
        adaptor = openexr_adaptor()
        if not adaptor:
            print(f"deepcut.conformance: {OPENEXR_UNAVAILABLE}", file=sys.stderr)
            return 2
        impl = Command(adaptor)
    else:
        label = "command"
        impl = Command(impl_name)
    label = args.label or label

    rows = []
    for c in cases:
        f32, f64, refused = run_deepcut(c)
        rel = 0.0
        for ch, want in c.expected.items():
            if ch in f64 and want != 0:
                rel = max(rel, abs(f64[ch] - want) / abs(want))
        dc_score = score(c, f32)
        row: Dict[str, object] = {
            "case": c.name,
            "setting": f"{c.model}/{c.coincidence}",
            "inputs": c.shape(),
            "deepcut_rel_f64": rel,
            "deepcut_abs_f32": dc_score.error,
            "deepcut_within": dc_score.within and not refused,
            "notes": [refused] if refused else ([] if dc_score.within else [f"deepcut outside: {dc_score.note}"]),
        }
        if impl is not None:
            try:
                got = impl(c)
                # Peers flatten to the channels they know: judge those of the expected ones
                # they return; the error column is over R, G, B, A, as the C++ peer table's.
                s = score(c, got, channels=[k for k in c.expected if k in got] if impl_name == "openimageio" else None)
                rgba = score(c, got, channels=[k for k in ("R", "G", "B", "A") if k in got])
                row.update(error=rgba.error, within=s.within, ran=True)
                if impl_name == "openimageio":
                    row["op"] = openimageio_op(c)
                if not s.within:
                    row["notes"].append(f"{label} outside: {s.note}")  # type: ignore[union-attr]
            except NotApplicable as e:
                row.update(error=None, within=None, ran=False)
                row["notes"].append(f"{label} n/a: {e}")  # type: ignore[union-attr]
            except Exception as e:  # a peer's own failure is a row, not the end of the run
                row.update(error=None, within=False, ran=True)
                row["notes"].append(f"{label} failed: {e}")  # type: ignore[union-attr]
        rows.append(row)

    head = "| case | model/coincidence | inputs | deepcut rel (f64) | deepcut abs (f32) |"
    rule = "|---|---|---|---|---|"
    if impl is not None:
        head += f" {label} abs | {label} verdict |"
        rule += "---|---|"
    else:
        head += " verdict |"
        rule += "---|"
    print(
        f"Conformance vectors ({len(rows)} cases) against the 50-digit oracle: deepcut's largest relative "
        "error (f64 path) and |error| (f32 path) over the expected channels"
        + (f", {label}'s largest |error| over R, G, B, A; the verdict is over every expected channel" if impl else "")
    )
    print(head + " notes |")
    print(rule + "---|")
    for r in rows:
        line = f"| {r['case']} | {r['setting']} | {r['inputs']} | {r['deepcut_rel_f64']:.2e} | {_show(r['deepcut_abs_f32'])} |"  # type: ignore[arg-type]
        if impl is not None:
            verdict = "n/a" if r["within"] is None else ("pass" if r["within"] else "FAIL")
            line += f" {_show(r['error'])} | {verdict} |"  # type: ignore[arg-type]
        else:
            line += f" {'pass' if r['deepcut_within'] else 'FAIL'} |"
        notes = " ".join("; ".join(r["notes"]).split()).replace("|", "/")  # type: ignore[arg-type]
        print(f"{line} {notes} |")

    dc_pass = sum(1 for r in rows if r["deepcut_within"])
    print(f"deepcut: {dc_pass}/{len(rows)} within their bound")
    status = 0 if dc_pass == len(rows) else 1
    if impl is not None:
        ran = [r for r in rows if r["ran"]]
        passed = sum(1 for r in ran if r["within"])
        close = sum(1 for r in ran if r["error"] is not None and r["error"] <= 1e-6)  # type: ignore[operator]
        print(
            f"{label}: {passed}/{len(ran)} within their bound, {close}/{len(ran)} within 1e-6 "
            f"(ran {len(ran)} of {len(rows)}; n/a {len(rows) - len(ran)})"
        )
        for what, subset in (("elements only", [r for r in ran if "H" not in str(r["inputs"])]),
                             ("with holdouts", [r for r in ran if "H" in str(r["inputs"])])):
            near = sum(1 for r in subset if r["error"] is not None and r["error"] <= 1e-6)  # type: ignore[operator]
            print(f"{label} {what}: {near}/{len(subset)} within 1e-6")
        status = 0 if passed == len(ran) else 1
        basic = [r for r in rows if r["case"] in BASIC]
        if ran and basic and not all(r["ran"] and r["within"] for r in basic):
            print(f"{label} is wrong on {', '.join(BASIC)}: the adaptor is broken", file=sys.stderr)
            status = 2
        if not ran:
            status = 2
    if args.json_out:
        with open(args.json_out, "w", encoding="utf-8") as f:
            json.dump({"impl": impl_name, "rows": rows}, f, indent=1)
    return status


if __name__ == "__main__":
    sys.exit(main())
