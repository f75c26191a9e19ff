"""The implementations the runner knows: deepcut itself, OpenImageIO through its Python module,
OpenEXR through an adaptor program, and any program speaking the stdin/stdout protocol."""

from __future__ import annotations

import json
import os
import shlex
import shutil
import subprocess
from typing import Dict, List, Optional, Tuple

import numpy as np

from .. import images as dc
from . import Case, Input, NotApplicable

RGBA = ("R", "G", "B", "A")
COLOURED = ("AR", "AG", "AB")


def deepcut_image(inp: Input) -> dc.Image:
    """A case input as a deepcut image (FLOAT channels, values refused if bad)."""
    img = dc.Image(np.array([[inp.count]], dtype=np.uint32), inp.columns, value_policy="reject")
    img.volume_model = inp.model
    return img


SLICE_NA = "a depth slice: peers and adaptors are handed whole inputs"


def run_deepcut(case: Case) -> Tuple[Dict[str, float], Dict[str, float], str]:
    """deepcut on a case: (f32 values through ``composite``, f64 values through
    ``composite_pixel``, why a path was refused or "")."""
    opts = dict(model=case.model, coincidence=case.coincidence)
    try:
        imgs = [deepcut_image(i) for i in case.inputs]
        if case.depth_slice:
            imgs = [dc.slice(i, *case.depth_slice, **opts) for i in imgs]
    except dc._capi.Error as e:
        return {}, {}, f"image refused: {e}"
    parts = [i.part for i in case.inputs]
    f64: Dict[str, float] = {}
    refused: List[str] = []
    for ch in case.expected:  # one channel per call: a missing channel hides no other
        try:
            f64.update(dc.composite_pixel(imgs, parts, 0, 0, [ch], **opts))
        except dc._capi.Error as e:
            refused.append(f"composite_pixel({ch}): {e}")
    f32: Dict[str, float] = {}
    try:
        with dc.composite(imgs, parts, **opts) as flat:
            names = flat.channel_names
            for ch in case.expected:
                if ch in names:
                    f32[ch] = float(flat.channel(ch)[0, 0])
    except dc._capi.Error as e:
        refused.append(f"composite: {e}")
    return f32, f64, "; ".join(refused)


# -- the channel set peers are given, as cpp_tests/conformance_peers_test.cpp writes its files


def unwritable(case: Case) -> str:
    """Why the inputs cannot be handed to a peer with one channel set, or ""."""
    for i in case.inputs:
        if i.count and "A" not in i.columns:
            return "an input has coloured alpha but no A"
        if i.count and "Z" not in i.columns:
            return "an input has no Z"
    return ""


def file_channels(case: Case) -> List[str]:
    """R, G, B, A, then AR, AG, AB if any input has them, then Z, and ZBack if any has it."""
    present = {c for i in case.inputs for c in i.channels}
    out = list(RGBA)
    if present & set(COLOURED):
        out += COLOURED
    out.append("Z")
    if "ZBack" in present:
        out.append("ZBack")
    return out


def columns_for(inp: Input, names: List[str]) -> List[np.ndarray]:
    """The input over ``names``: missing colours 0, a missing ZBack is Z (a point), a missing
    AR/AG/AB is A (grey alpha); samples in stored order."""
    out = []
    for n in names:
        if n in inp.columns:
            out.append(inp.columns[n])
        elif n == "ZBack":
            out.append(inp.columns["Z"])
        elif n in COLOURED:
            out.append(inp.columns["A"])
        else:
            out.append(np.zeros(inp.count, dtype=np.float32))
    return out


# -- OpenImageIO


def _oiio():
    try:
        import OpenImageIO as oiio  # type: ignore[import-not-found]
    except ImportError:
        return None
    return oiio


def openimageio_available() -> str:
    """"" if the OpenImageIO adaptor can run, else why not."""
    return "" if _oiio() else "OpenImageIO's Python module is not installed (Debian: python3-openimageio)"


def _oiio_buf(oiio, inp: Input, names: List[str]):
    spec = oiio.ImageSpec(1, 1, len(names), oiio.FLOAT)
    spec.channelnames = tuple(names)
    spec.alpha_channel = names.index("A")
    spec.z_channel = names.index("Z")
    spec.deep = True
    buf = oiio.ImageBuf(spec)
    buf.set_deep_samples(0, 0, 0, inp.count)
    for c, column in enumerate(columns_for(inp, names)):
        for s in range(inp.count):
            buf.set_deep_value(0, 0, 0, c, s, float(column[s]))
    return buf


def _checked(buf, what: str):
    if buf.has_error:
        raise RuntimeError(f"{what}: {buf.geterror()}")
    return buf


def run_openimageio(case: Case) -> Dict[str, float]:
    """OpenImageIO on a case: ``flatten`` (one element), ``deep_merge`` then ``flatten``
    (several), with holdouts ``deep_holdout(merged elements, merged holdouts)`` first."""
    oiio = _oiio()
    if oiio is None:
        raise NotApplicable(openimageio_available())
    if case.depth_slice:
        raise NotApplicable(SLICE_NA)
    why = unwritable(case)
    if why:
        raise NotApplicable(why)
    if not case.elements:
        raise NotApplicable("no element")
    names = file_channels(case)
    algo = oiio.ImageBufAlgo

    def merge_all(inputs: List[Input]):
        bufs = [_oiio_buf(oiio, i, names) for i in inputs]
        merged = bufs[0]
        for b in bufs[1:]:
            merged = _checked(algo.deep_merge(merged, b), "deep_merge")
        return merged

    merged = merge_all(case.elements)
    if case.holdouts:
        merged = _checked(algo.deep_holdout(merged, merge_all(case.holdouts)), "deep_holdout")
    flat = _checked(algo.flatten(merged), "flatten")
    spec = flat.spec()
    pixel = flat.getpixel(0, 0)
    out = {}
    for ch in names:
        index = spec.channelindex(ch)
        if ch in case.expected and index >= 0:
            out[ch] = float(pixel[index])
    return out


def openimageio_op(case: Case) -> str:
    if case.holdouts:
        return "deep_holdout"
    return "deep_merge" if len(case.elements) > 1 else "flatten"


# -- programs speaking the protocol


def case_message(case: Case) -> str:
    """What a program is sent on stdin: one JSON object, the case as it is in the vectors
    file, plus ``"channels"``: the channel set a file-based adaptor may write every input
    with (see :func:`file_channels`)."""
    message = dict(case.raw)
    if not unwritable(case):
        message["channels"] = file_channels(case)
    return json.dumps(message)


class Command:
    """A program run once per case: the case on stdin (:func:`case_message`); on stdout one
    JSON object of flat values (``{"R": 0.25, "G": 0.125, "B": 0, "A": 0.375}``) or
    ``{"not_applicable": "why"}``; a non-zero exit is a failure of that case."""

    def __init__(self, command: str, timeout: float = 60.0) -> None:
        self.argv = shlex.split(command)
        if not self.argv:
            raise ValueError("empty command")
        self.command = command
        self.timeout = timeout

    def __call__(self, case: Case) -> Dict[str, float]:
        if case.depth_slice:
            raise NotApplicable(SLICE_NA)
        try:
            done = subprocess.run(
                self.argv, input=case_message(case), capture_output=True, text=True, timeout=self.timeout
            )
        except FileNotFoundError:
            raise RuntimeError(f"cannot run {self.argv[0]!r}: not found") from None
        except subprocess.TimeoutExpired:
            raise RuntimeError(f"{self.command} took more than {self.timeout:.0f} s") from None
        if done.returncode != 0:
            tail = done.stderr.strip().splitlines()[-1:] or [""]
            raise RuntimeError(f"exit status {done.returncode}: {tail[0]}")
        try:
            answer = json.loads(done.stdout)
        except json.JSONDecodeError:
            raise RuntimeError(f"stdout is not one JSON object: {done.stdout[:80]!r}") from None
        if not isinstance(answer, dict):
            raise RuntimeError("stdout is not a JSON object")
        if "not_applicable" in answer:
            raise NotApplicable(str(answer["not_applicable"]))
        try:
            return {str(k): float(v) for k, v in answer.items()}
        except (TypeError, ValueError):
            raise RuntimeError(f"stdout values are not numbers: {done.stdout[:80]!r}") from None


# -- OpenEXR


def openexr_adaptor() -> Optional[str]:
    """The OpenEXR adaptor program: ``$DEEPCUT_OPENEXR_ADAPTOR``, or
    ``deepcut_openexr_adaptor`` on PATH (built by CMake with the C++ tests)."""
    return os.environ.get("DEEPCUT_OPENEXR_ADAPTOR") or shutil.which("deepcut_openexr_adaptor")


OPENEXR_UNAVAILABLE = (
    "OpenEXR has no Python binding of CompositeDeepScanLine (Debian 12 ships no OpenEXR Python "
    "module at all); --impl openexr runs the C++ adaptor deepcut_openexr_adaptor, built by CMake "
    "beside the C++ tests: put it on PATH or set DEEPCUT_OPENEXR_ADAPTOR"
)
