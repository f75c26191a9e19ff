"""python -m deepcut.conformance [--impl deepcut|openimageio|openexr|COMMAND]... [--cases FILTER]

Checks implementations against deepcut's conformance vectors and prints a Markdown table:
per case, deepcut's largest relative error on its double path and largest |error| on its
float path, then for each implementation asked for its largest |error| over R, G, B, A and
its verdict against the case's bound (widened by f32 rounding), and notes. Exit status: 0
when every case each implementation ran is within its bound, 1 when some are not, 2 when an
implementation could not be run at all or is wrong on single_point (a broken adaptor).
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import sys
from dataclasses import dataclass
from typing import Callable, Dict, List, Optional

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


@dataclass
class Peer:
    name: str  # as given to --impl
    label: str  # in the table
    run: Callable[[Case], Dict[str, float]]
    # Peers flatten to the channels they know: judge only the expected ones they return.
    partial: bool = False


def _show(e: Optional[float]) -> str:
    return "n/a" if e is None else f"{e:.2e}"


def _select(cases: List[Case], pattern: Optional[str]) -> List[Case]:
    if not pattern:
        return cases
    glob = pattern if any(ch in pattern for ch in "*?[") else f"*{pattern}*"
    return [c for c in cases if fnmatch.fnmatchcase(c.name, glob)]


def _peer(name: str, label: Optional[str]) -> Peer:
    """The implementation called ``name``; raises RuntimeError when it cannot be run here."""
    if name == "openimageio":
        why = openimageio_available()
        if why:
            raise RuntimeError(why)
        return Peer(name, label or "OpenImageIO", run_openimageio, partial=True)
    if name == "openexr":
        adaptor = openexr_adaptor()
        if not adaptor:
            raise RuntimeError(OPENEXR_UNAVAILABLE)
        return Peer(name, label or "OpenEXR", Command(adaptor))
    return Peer(name, label or "command", Command(name))


def _judge(peer: Peer, c: Case) -> Dict[str, object]:
    """One implementation on one case: error over R, G, B, A, verdict, note."""
    try:
        got = peer.run(c)
    except NotApplicable as e:
        return {"error": None, "within": None, "ran": False, "note": f"{peer.label} n/a: {e}"}
    except Exception as e:  # a peer's own failure is a row, not the end of the run
        return {"error": None, "within": False, "ran": True, "note": f"{peer.label} failed: {e}"}
    s = score(c, got, channels=[k for k in c.expected if k in got] if peer.partial else None)
    rgba = score(c, got, channels=[k for k in ("R", "G", "B", "A") if k in got])
    out: Dict[str, object] = {"error": rgba.error, "within": s.within, "ran": True, "note": ""}
    if not s.within:
        out["note"] = f"{peer.label} outside: {s.note}"
    return out


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m deepcut.conformance", description=__doc__.split("\n\n")[1])
    parser.add_argument(
        "--impl",
        action="append",
        default=[],
        help="deepcut (the default), openimageio, openexr, or a command line that reads a case on "
        "stdin and writes its flat values on stdout (tests/vectors/README.md); repeat for several",
    )
    parser.add_argument("--cases", help="only cases whose name contains this text (or matches this glob)")
    parser.add_argument("--vectors", help="the vectors file (default: the installed copy)")
    parser.add_argument("--json", dest="json_out", help="also write every row as JSON to this file")
    parser.add_argument("--label", action="append", default=[], help="a name for each --impl in the table")
    args = parser.parse_args(argv)

    try:
        cases = _select(load(args.vectors or default_path()), args.cases)
    except (OSError, ValueError, KeyError) as e:
        print(f"deepcut.conformance: cannot read the vectors: {e}", file=sys.stderr)
        return 2
    if not cases:
        print(f"deepcut.conformance: no case matches {args.cases!r}", file=sys.stderr)
        return 2
    names = [n for n in args.impl if n != "deepcut"]
    peers: List[Peer] = []
    for i, name in enumerate(names):
        try:
            peers.append(_peer(name, args.label[i] if i < len(args.label) else None))
        except RuntimeError as e:
            print(f"deepcut.conformance: {name}: {e}", file=sys.stderr)
            return 2

    rows = []
    for c in cases:
        f32, f64, refused = run_deepcut(c)
        rel = 0.0
        for ch, want in c.expected.items():
            if ch in f64 and want != 0:
                rel = max(rel, abs(f64[ch] - want) / abs(want))
        mine = score(c, f32)
        notes = [refused] if refused else ([] if mine.within else [f"deepcut outside: {mine.note}"])
        results = {}
        for p in peers:
            r = _judge(p, c)
            if p.name == "openimageio" and r["ran"]:
                r["op"] = openimageio_op(c)
            if r["note"]:
                notes.append(str(r["note"]))
            results[p.name] = r
        rows.append(
            {
                "case": c.name,
                "setting": f"{c.model}/{c.coincidence}",
                "inputs": c.shape(),
                "deepcut_rel_f64": rel,
                "deepcut_abs_f32": mine.error,
                "deepcut_within": mine.within and not refused,
                "results": results,
                "notes": notes,
            }
        )

    title = (
        f"Conformance vectors ({len(rows)} cases) against the 50-digit oracle: deepcut's largest relative "
        "error (f64 path) and |error| (f32 path) over the expected channels"
    )
    if peers:
        title += "; each implementation's largest |error| over R, G, B, A, its verdict over every expected channel"
    head = "| case | model/coincidence | inputs | deepcut rel (f64) | deepcut abs (f32) | deepcut verdict |"
    for p in peers:
        head += f" {p.label} abs | {p.label} verdict |" + (f" {p.label} op |" if p.name == "openimageio" else "")
    print(title)
    print(head + " notes |")
    print("|" + "---|" * (head.count("|")))
    for r in rows:
        line = (
            f"| {r['case']} | {r['setting']} | {r['inputs']} | {r['deepcut_rel_f64']:.2e} | "
            f"{_show(r['deepcut_abs_f32'])} | {'pass' if r['deepcut_within'] else 'FAIL'} |"  # type: ignore[arg-type]
        )
        for p in peers:
            res = r["results"][p.name]  # type: ignore[index]
            verdict = "n/a" if res["within"] is None else ("pass" if res["within"] else "FAIL")
            line += f" {_show(res['error'])} | {verdict} |"
            if p.name == "openimageio":
                line += f" {res.get('op', 'n/a')} |"
        notes = " ".join("; ".join(r["notes"]).split()).replace("|", "/")  # type: ignore[arg-type]
        print(f"{line} {notes} |")

    mine_pass = sum(1 for r in rows if r["deepcut_within"])
    print(f"deepcut: {mine_pass}/{len(rows)} within their bound")
    status = 0 if mine_pass == len(rows) else 1
    for p in peers:
        res = [r["results"][p.name] for r in rows]  # type: ignore[index]
        ran = [x for x in res if x["ran"]]
        passed = sum(1 for x in ran if x["within"])
        print(
            f"{p.label}: {passed}/{len(ran)} within their bound (ran {len(ran)} of {len(rows)}; "
            f"n/a {len(rows) - len(ran)})"
        )
        for what, holdouts in (("elements only", False), ("with holdouts", True)):
            subset = [x for r, x in zip(rows, res) if x["ran"] and ("H" in str(r["inputs"])) == holdouts]
            near = sum(1 for x in subset if x["error"] is not None and x["error"] <= 1e-6)
            print(f"{p.label} {what}: {near}/{len(subset)} within 1e-6 of the oracle")
        if passed < len(ran):
            status = max(status, 1)
        basic = [x for r, x in zip(rows, res) if r["case"] in BASIC]
        if not all(x["ran"] and x["within"] for x in basic):
            print(f"{p.label} is wrong on {', '.join(BASIC)}: the adaptor is broken", file=sys.stderr)
            status = 2
    if args.json_out:
        with open(args.json_out, "w", encoding="utf-8") as f:
            json.dump({"impls": ["deepcut"] + [p.name for p in peers], "rows": rows}, f, indent=1)
    return status


if __name__ == "__main__":
    sys.exit(main())
