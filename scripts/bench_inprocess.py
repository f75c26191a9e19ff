#!/usr/bin/env python3
"""In process, into the output the caller already has: OpenImageIO 3.2's ImageBufAlgo
(`flatten`, and `deep_merge` twice then `flatten` for the merge) against deepcut's
`flatten_into` / `merge_flat_into` writing into a preallocated NumPy array, and deepcut's
allocating `flatten` / `merge_flat` for reference, on the same deep files read by each, with
the same threads, best of N rounds that call both sides in turn; beside every speed the
largest difference between the two flat results (R, G, B, A). Cases: the LowRes merge+flatten (Balls, Leaves, Trunks), the flatten
of Balls, and a sparse 1920x1080 frame (Trunks cropped to that window at -448,-252, written by
deepcut.files.crop), into the array as it is (every pixel written) and with keep_empty (the
caller cleared it once: only pixels with samples are written).

It runs in a virtual environment holding the `openimageio==3.2.*` wheel and this checkout's
deepcut package: --venv DIR (default $DEEPCUT_PEERS_VENV or build/peers-venv) is made with
scripts/peers_venv.sh when it lacks OpenImageIO, and deepcut is installed into it with
`pip install --no-build-isolation --no-deps ./python`, DEEPCUT_LIBRARY naming --library (default
$CARGO_TARGET_DIR/release/libdeepcut.so, built with cargo when missing). Prints a markdown table
and writes it to --out (default bench/results/inprocess.md).

    python3 scripts/bench_inprocess.py [--venv DIR] [--library PATH] [--data DIR] \\
        [--threads 2] [--runs 15] [--out FILE]
"""
import argparse
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
LOWRES = "openexr-images/v2/LowResLeftView"
# The sparse frame: 1920x1080 at (-448, -252), Trunks in the middle of it.
FRAME = (-448, -252, 1471, 827)
TARGETS = {"merge": 100, "flatten": 20, "sparse": 20}


def prepare(a):
    """Makes or checks the venv, installs deepcut into it, and runs the measurement there."""
    # Paths resolved here: the measurement runs from another folder.
    venv = Path(a.venv or os.environ.get("DEEPCUT_PEERS_VENV") or ROOT / "build" / "peers-venv").resolve()
    python = venv / "bin" / "python"
    def has(modules):
        return python.exists() and not subprocess.run([str(python), "-c", f"import {modules}"], capture_output=True).returncode

    if not has("OpenImageIO, numpy"):
        subprocess.run(["bash", str(ROOT / "scripts" / "peers_venv.sh"), str(venv)], check=True, stdout=sys.stderr)
    # What building the package without isolation needs.
    if not has("setuptools, wheel"):
        subprocess.run([str(python), "-m", "pip", "install", "-q", "setuptools>=61", "wheel"], check=True, stdout=sys.stderr)
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    library = Path(a.library) if a.library else target / "release" / "libdeepcut.so"
    if not a.library and not library.exists():
        subprocess.run(["cargo", "build", "--release", "--locked", "-p", "deepcut", "--lib"], cwd=ROOT, check=True)
    env = dict(os.environ, DEEPCUT_LIBRARY=str(library.resolve()))
    subprocess.run(
        [str(python), "-m", "pip", "install", "-q", "--no-build-isolation", "--no-deps", "--force-reinstall", str(ROOT / "python")],
        check=True,
        env=env,
        stdout=sys.stderr,
    )
    env.pop("DEEPCUT_LIBRARY")  # the installed package's own copy
    args = ["--measure", "--data", str(Path(a.data).resolve()), "--threads", str(a.threads), "--runs", str(a.runs),
            "--out", str(Path(a.out).resolve())]
    # From outside the checkout, so that the installed package is the one imported.
    return subprocess.run([str(python), str(Path(__file__).resolve()), *args], env=env, cwd=tempfile.gettempdir()).returncode


WARM_UP_S = 0.25
# A call shorter than this is made several times in a row in each round of `best`, at most
# REPEATS times.
ROUND_MS = 25
REPEATS = 50


def best(runs, *fs):
    """The best of `runs` rounds of timed calls of each of `fs`, in ms, the rounds shared (each
    round calls every one of `fs`, the order turned each round) so that all of them see the
    same spells of a shared host's speed. In a round a call shorter than `ROUND_MS` is made
    several times in a row (at most `REPEATS`), as a caller calling it in a loop would, so that
    its best is taken with its own data in the caches rather than the call before's. Untimed
    rounds for `WARM_UP_S` (at least one) come first: on this kind of machine the first tens of
    milliseconds of a burst of calls run at up to half speed."""
    start = time.perf_counter()
    first = []
    for f in fs:
        t = time.perf_counter()
        f()
        first.append(time.perf_counter() - t)
    repeats = [max(1, min(REPEATS, math.ceil(ROUND_MS / 1e3 / max(t, 1e-9)))) for t in first]
    rounds = [(k, f, n) for k, (f, n) in enumerate(zip(fs, repeats))]
    while time.perf_counter() - start < WARM_UP_S:
        for f in fs:
            f()
    times = [[] for _ in fs]
    for r in range(runs):
        for k, f, n in rounds if r % 2 == 0 else rounds[::-1]:
            for _ in range(n):
                t = time.perf_counter()
                f()
                times[k].append(time.perf_counter() - t)
    return [min(t) * 1e3 for t in times]


def measure(a):
    import numpy as np
    import OpenImageIO as oiio

    import deepcut

    if not oiio.VERSION_STRING.startswith("3.2"):
        raise SystemExit(f"OpenImageIO {oiio.VERSION_STRING}, not 3.2: use a venv with openimageio==3.2.*")
    oiio.attribute("threads", a.threads)
    oiio.attribute("exr_threads", a.threads)
    options = deepcut.Options(threads=a.threads)
    algo = oiio.ImageBufAlgo
    names = ["R", "G", "B", "A", "Z"]
    compared = ["R", "G", "B", "A"]

    def read_oiio(path):
        buf = oiio.ImageBuf(str(path))
        if not buf.read(force=True):
            raise SystemExit(f"OpenImageIO cannot read {path}: {buf.geterror()}")
        return buf

    def oiio_values(buf):
        """A flat ImageBuf's compared channels as (height, width, channels) float32."""
        px = buf.get_pixels(oiio.FLOAT)
        have = list(buf.spec().channelnames)
        return np.stack([px[..., have.index(n)] for n in compared], axis=-1)

    def oiio_flatten(src, *theirs):
        """The faster of OpenImageIO's two flattens (into a new ImageBuf, or into a dst it has
        already made, its pixels reused) with the result, and the best times of `theirs`, the
        calls taken in turn with OpenImageIO's."""
        dst = algo.flatten(src, nthreads=a.threads)
        fresh, reused, *rest = best(
            a.runs, lambda: algo.flatten(src, nthreads=a.threads), lambda: algo.flatten(dst, src, nthreads=a.threads), *theirs
        )
        return min(fresh, reused), ("new" if fresh <= reused else "reused"), dst, rest

    load_before = os.getloadavg()
    data = Path(a.data)
    paths = [data / LOWRES / f"{n}.exr" for n in ("Balls", "Leaves", "Trunks")]
    missing = [p for p in paths if not p.exists()]
    if missing:
        raise SystemExit(f"missing {missing[0]} (set --data)")
    tmp = Path(tempfile.mkdtemp(prefix="deepcut-inprocess-"))
    sparse_path = tmp / "trunks-1920x1080.exr"
    deepcut.files.crop(paths[2], FRAME, sparse_path)

    ours = [deepcut.read(p) for p in paths]
    theirs = [read_oiio(p) for p in paths]
    sparse, sparse_oiio = deepcut.read(sparse_path), read_oiio(sparse_path)
    rows = []

    def array_for(window):
        x0, y0, x1, y1 = window
        return np.zeros((y1 - y0 + 1, x1 - x0 + 1, len(names)), dtype=np.float32)

    def row(case, what, target, oiio_ms, how, into_ms, alloc_ms, diff, note=""):
        rows.append((case, what, target, oiio_ms, how, into_ms, alloc_ms, diff, note))

    def diff_of(flat_buf, out):
        return float(np.max(np.abs(oiio_values(flat_buf) - out[..., : len(compared)])))

    # LowRes merge + flatten.
    def oiio_merge():
        m = algo.deep_merge(theirs[0], theirs[1], nthreads=a.threads)
        m = algo.deep_merge(m, theirs[2], nthreads=a.threads)
        return algo.flatten(m, nthreads=a.threads)

    window = deepcut.merge_flat(ours).window
    out = array_for(window)
    t_oiio, t_into, t_alloc = best(
        a.runs,
        oiio_merge,
        lambda: deepcut.merge_flat_into(ours, out, channels=names, window=window, options=options),
        lambda: deepcut.merge_flat(ours, options),
    )
    pixels = (window[2] - window[0] + 1) * (window[3] - window[1] + 1)
    row("merge", f"LowRes merge+flatten (3 files, {pixels:,} px)", TARGETS["merge"], t_oiio, "deep_merge ×2 + flatten", t_into, t_alloc, diff_of(oiio_merge(), out))

    # Flatten of Balls.
    window = ours[0].window
    out = array_for(window)
    t_oiio, how, flat_buf, (t_into, t_alloc) = oiio_flatten(
        theirs[0],
        lambda: deepcut.flatten_into(ours[0], out, channels=names, window=window, options=options),
        lambda: deepcut.flatten(ours[0], options),
    )
    row("flatten", "flatten of Balls (764×406)", TARGETS["flatten"], t_oiio, f"flatten ({how} dst)", t_into, t_alloc, diff_of(flat_buf, out))

    # The sparse frame: every pixel written, then only the non-empty ones.
    out_all, out_keep = array_for(FRAME), array_for(FRAME)
    t_oiio, how, flat_buf, (t_all, t_keep, t_alloc) = oiio_flatten(
        sparse_oiio,
        lambda: deepcut.flatten_into(sparse, out_all, channels=names, window=FRAME, options=options),
        lambda: deepcut.flatten_into(sparse, out_keep, channels=names, window=FRAME, keep_empty=True, options=options),
        lambda: deepcut.flatten(sparse, options),
    )
    d_all = diff_of(flat_buf, out_all)
    d_keep = diff_of(flat_buf, out_keep)
    row("sparse", "sparse 1920×1080 flatten (Trunks), keep_empty", TARGETS["sparse"], t_oiio, f"flatten ({how} dst)", t_keep, t_alloc, d_keep, "array cleared once, only pixels with samples written")
    row("sparse", "sparse 1920×1080 flatten (Trunks), every pixel", None, t_oiio, f"flatten ({how} dst)", t_all, t_alloc, d_all, "the 41 MB array rewritten each call")

    load = os.getloadavg()
    revision = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
    lines = [
        f"In process, OpenImageIO {oiio.VERSION_STRING} (wheel) against deepcut {deepcut.version()} "
        f"(revision {revision.stdout.strip() or 'unknown'}) "
        f"into a preallocated float32 NumPy array; {a.threads} threads each, best of {a.runs} rounds shared by both sides "
        f"(in each, a call under {ROUND_MS} ms made up to {REPEATS} times in a row) after {WARM_UP_S:g} s of untimed rounds; load average (1 min) {load_before[0]:.2f} before, {load[0]:.2f} after, on "
        f"{os.cpu_count()} cores. "
        "Max |diff|: the largest difference between the two flat results over R, G, B, A.",
        "",
        "| case | OpenImageIO | ms | deepcut into | × | deepcut allocating | × | max \\|diff\\| | target | |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---|",
    ]
    for case, what, target, t_oiio, how, t_into, t_alloc, diff, note in rows:
        ratio = t_oiio / t_into
        verdict = "" if target is None else ("met" if ratio >= target else "**not met**")
        lines.append(
            f"| {what} | {how} | {t_oiio:.1f} | {t_into:.2f} ms | {ratio:.1f}× | {t_alloc:.2f} ms | "
            f"{t_oiio / t_alloc:.1f}× | {diff:.2g} | {'≥ %d×' % target if target else '—'} {verdict} | {note} |"
        )
    table = "\n".join(lines) + "\n"
    print(table)
    out_path = Path(a.out)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    out_path.write_text(table)
    for f in tmp.iterdir():
        f.unlink()
    tmp.rmdir()
    return 0


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--venv", help="the venv to run in (made when it lacks OpenImageIO)")
    p.add_argument("--library", help="the built libdeepcut.so")
    p.add_argument("--data", default=os.environ.get("DEEPCUT_DATA", str(ROOT.parent / "shared" / "data")))
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--runs", type=int, default=15)
    p.add_argument("--out", default=str(ROOT / "bench" / "results" / "inprocess.md"))
    p.add_argument("--measure", action="store_true", help=argparse.SUPPRESS)
    a = p.parse_args()
    a.out = str(Path(a.out).resolve())
    a.data = str(Path(a.data).resolve())
    sys.exit(measure(a) if a.measure else prepare(a))


if __name__ == "__main__":
    main()
