#!/usr/bin/env python3
"""Reading deep files in process, today's readers side by side: OpenEXR 3.5's Python `File`
(the `openexr` wheel), OpenImageIO 3.x's `ImageBuf` (the `openimageio` wheel) and deepcut's
`read` (its ctypes package over the library built from this checkout), on the shared deep
files, best of N reads each, the same threads. Runs in the venv of scripts/peers_venv.sh;
prints a markdown table and writes it to --out.

    "$(bash scripts/peers_venv.sh)"/bin/python scripts/bench_readers.py \\
        --library target/release/libdeepcut.so --data ../shared/data --threads 2 [--runs 7] [--out F]
"""
import argparse
import os
import sys
import time
from pathlib import Path

FILES = [
    "openexr-images/v2/LowResLeftView/Balls.exr",
    "openexr-images/v2/LowResLeftView/Leaves.exr",
    "openexr-images/v2/LowResLeftView/Trunks.exr",
    "openexr-test-images/42.deep.exr",
    "openexr-test-images/objectid.deep.exr",
]


def best(runs, f):
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return min(times)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--library", required=True, help="the built libdeepcut.so")
    p.add_argument("--data", required=True)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--runs", type=int, default=7)
    p.add_argument("--out")
    a = p.parse_args()
    os.environ["DEEPCUT_LIBRARY"] = str(Path(a.library).resolve())
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "python"))
    import OpenEXR
    import OpenImageIO as oiio
    import deepcut

    oiio.attribute("threads", a.threads)
    oiio.attribute("exr_threads", a.threads)

    def read_oiio(path):
        buf = oiio.ImageBuf(path)
        if not buf.read(force=True):
            raise SystemExit(f"OpenImageIO cannot read {path}: {buf.geterror()}")
        return buf.deepdata().samples(0)

    rows = []
    for rel in FILES:
        path = str(Path(a.data) / rel)
        if not Path(path).is_file():
            continue
        ours = best(a.runs, lambda: deepcut.read(path))
        try:
            exr = best(a.runs, lambda: OpenEXR.File(path))
        except RuntimeError as e:  # 3.5's Python module refuses some attributes (deepImageState)
            exr = str(e)
        imagebuf = best(a.runs, lambda: read_oiio(path))
        rows.append((Path(rel).name, Path(path).stat().st_size, ours, exr, imagebuf))
    md = [
        "# Reading deep files in process",
        "",
        f"Best of {a.runs} reads, {a.threads} threads; OpenEXR {OpenEXR.__version__} (Python `File`), "
        f"OpenImageIO {oiio.VERSION_STRING} (`ImageBuf.read`), deepcut `read` (library at {a.library}).",
        "",
        "| file | bytes | deepcut ms | OpenEXR ms | ratio | OpenImageIO ms | ratio |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for name, size, ours, exr, imagebuf in rows:
        theirs = (f"{exr * 1e3:.1f} | {exr / ours:.1f}×" if isinstance(exr, float)
                  else f"refused ({exr}) | —")
        md.append(f"| {name} | {size} | {ours * 1e3:.1f} | {theirs} | "
                  f"{imagebuf * 1e3:.1f} | {imagebuf / ours:.1f}× |")
    text = "\n".join(md) + "\n"
    print(text)
    if a.out:
        Path(a.out).write_text(text)


if __name__ == "__main__":
    main()
