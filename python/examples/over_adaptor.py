#!/usr/bin/env python3
"""An example adaptor for `python -m deepcut.conformance --impl COMMAND`.

It reads one case on stdin and writes one JSON object of flat values on stdout. The
compositor here is the textbook one: every sample of every element treated as a point at its
Z, sorted by Z (stable: input order, then stored order, for equal depths) and composited with
`over`. It declines cases with holdouts or coloured alpha. Replace `composite` with a call into
your own compositor (a subprocess, a Nuke script, a library binding): nothing else changes.

    python -m deepcut.conformance --impl "python3 python/examples/over_adaptor.py"
"""

import json
import sys


def composite(case):
    samples = []
    for index, inp in enumerate(case["inputs"]):
        if inp["part"] != "element":
            raise LookupError("holdouts: this compositor has no cutout")
        names = inp["channels"]
        if any(n in names for n in ("AR", "AG", "AB")):
            raise LookupError("coloured alpha")
        for stored, row in enumerate(inp["samples"]):
            values = {n: float(v) for n, v in zip(names, row)}
            samples.append((values["Z"], index, stored, values))
    samples.sort(key=lambda s: s[:3])
    out = {channel: 0.0 for channel in case["expected"]}
    for _, _, _, values in samples:
        alpha = values.get("A", 0.0)
        for channel in out:
            if channel != "A":
                out[channel] += (1.0 - out["A"]) * values.get(channel, 0.0)
        out["A"] += (1.0 - out["A"]) * alpha
    return out


def main():
    case = json.load(sys.stdin)
    try:
        answer = composite(case)
    except LookupError as why:
        answer = {"not_applicable": str(why)}
    json.dump(answer, sys.stdout)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
