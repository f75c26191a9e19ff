"""The conformance kit: deepcut's oracle vectors, and a runner for any deep compositor.

The vectors (``conformance.json``, described by ``conformance.schema.json`` beside it) are
one-pixel cases computed by a 50-digit oracle (``scripts/oracle.py``). An implementation is
a function from a :class:`Case` to its flat values (``{"R": ..., "A": ...}``); it may raise
:class:`NotApplicable` for operations it does not have. :func:`score` judges the values
against the case's bound, widened by the rounding of a float result. Run
``python -m deepcut.conformance --help`` for the command line.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Dict, List, Optional, Tuple

import numpy as np

__all__ = ["Case", "Input", "NotApplicable", "load", "default_path", "float_allowance", "score", "Score"]

FLT_MIN = float(np.finfo(np.float32).tiny)


class NotApplicable(Exception):
    """The implementation has no such operation (the reason is the message)."""


@dataclass
class Input:
    """One input of a case: a one-pixel deep image (window 0,0,0,0) and its part."""

    part: str
    channels: List[str]
    columns: Dict[str, np.ndarray]
    count: int
    # The model the input records ("linear", "exponential"), or None: the case's applies.
    model: Optional[str] = None


@dataclass
class Case:
    name: str
    why: str
    model: str
    coincidence: str
    inputs: List[Input]
    expected: Dict[str, float]
    expected_text: Dict[str, str]
    relative: float
    absolute: float
    bound_reason: str
    known_failure: str = ""
    raw: dict = field(default_factory=dict, repr=False)
    # [near, far): the inputs are cut to this depth slice before compositing (deepcut only).
    depth_slice: Optional[Tuple[float, float]] = None

    @property
    def elements(self) -> List[Input]:
        return [i for i in self.inputs if i.part == "element"]

    @property
    def holdouts(self) -> List[Input]:
        return [i for i in self.inputs if i.part == "holdout"]

    def allowed(self, want: float) -> float:
        """|got - want| allowed for an answer before rounding: max(relative·|want|, absolute)."""
        return max(self.relative * abs(want), self.absolute)

    def shape(self) -> str:
        e, h = len(self.elements), len(self.holdouts)
        return f"{e}E" + (f"+{h}H" if h else "")


def float_allowance(case: Case, want: float) -> float:
    """The bound for a float (f32) result: the case's bound, plus half an ulp of rounding to
    f32 (2^-24 relative), plus FLT_MIN for results in f32's subnormal range."""
    return case.allowed(want) + abs(want) * 2.0**-24 + FLT_MIN


def input_value(text: str) -> np.float32:
    """An input number (decimal or ``inf``) as the f32 the oracle computed with; the oracle
    writes only values whose f64 reading rounds to the same f32."""
    try:
        return np.float32(float(text))
    except ValueError:
        raise ValueError(f"vectors: bad input number {text!r}") from None


def default_path() -> Path:
    """``$DEEPCUT_VECTORS``, the copy installed with the package, or the checkout's
    ``tests/vectors/conformance.json``."""
    env = os.environ.get("DEEPCUT_VECTORS")
    if env:
        return Path(env)
    here = Path(__file__).resolve().parent
    for candidate in (here / "vectors" / "conformance.json", here.parents[2] / "tests" / "vectors" / "conformance.json"):
        if candidate.exists():
            return candidate
    raise FileNotFoundError("conformance.json not found: pass --vectors or set DEEPCUT_VECTORS")


def parse_case(j: dict) -> Case:
    """One case object of the vectors' ``cases`` array (see conformance.schema.json)."""
    name = j["name"]
    inputs = []
    for i in j["inputs"]:
        if i["part"] not in ("element", "holdout"):
            raise ValueError(f"vectors: {name}: unknown part {i['part']!r}")
        channels = list(i["channels"])
        rows = i["samples"]
        for row in rows:
            if len(row) != len(channels):
                raise ValueError(f"vectors: {name}: a sample has {len(row)} values for {len(channels)} channels")
        columns = {
            c: np.array([input_value(row[k]) for row in rows], dtype=np.float32) for k, c in enumerate(channels)
        }
        inputs.append(Input(i["part"], channels, columns, len(rows), i.get("model")))
    bound = j["bound"]
    return Case(
        name=name,
        why=j.get("why", ""),
        model=j["model"],
        coincidence=j["coincidence"],
        inputs=inputs,
        expected={k: float(v) for k, v in j["expected"].items()},
        expected_text=dict(j["expected"]),
        relative=float(bound["relative"]),
        absolute=float(bound["absolute"]),
        bound_reason=bound.get("reason", ""),
        known_failure=j.get("known_failure", ""),
        depth_slice=(tuple(float(input_value(v)) for v in j["slice"]) if "slice" in j else None),
        raw=j,
    )


def load(path: Optional[os.PathLike] = None) -> List[Case]:
    """Every case of a vectors file."""
    with open(path or default_path(), encoding="utf-8") as f:
        doc = json.load(f)
    if not str(doc.get("format", "")).startswith("deepcut conformance vectors"):
        raise ValueError(f"{path}: not a deepcut conformance vectors file")
    return [parse_case(c) for c in doc["cases"]]


@dataclass
class Score:
    """An implementation's answer to a case: ``error`` is the largest |got - want| over the
    expected channels it returned (None: n/a), ``within`` whether every expected channel is
    within :func:`float_allowance`, ``note`` why not or why n/a."""

    error: Optional[float]
    within: bool
    note: str = ""


def score(case: Case, got: Dict[str, float], channels: Optional[List[str]] = None) -> Score:
    """Judges ``got`` against the case: every expected channel (or those of ``channels``)
    must be present and within the float bound."""
    error = 0.0
    outside = []
    for ch, want in case.expected.items():
        if channels is not None and ch not in channels:
            continue
        if ch not in got:
            outside.append(f"{ch} missing")
            continue
        d = abs(float(got[ch]) - want)
        if math.isnan(d):
            d = math.inf
        error = max(error, d)
        if d > float_allowance(case, want):
            outside.append(f"{ch} {float(got[ch]):.9g} want {want:.9g}")
    return Score(error, not outside, "; ".join(outside))


Implementation = Callable[[Case], Dict[str, float]]
