"""Deepens a flat EXR file with OpenImageIO's ImageBufAlgo.deepen and saves what it made, for
test_deep_ops.py to compare sample for sample with deepcut's deepen. Runs in whatever Python
has OpenImageIO: today's wheel (the peers venv of tool_venvs.py) or Debian's 2.4.

    python peer_deepen.py FLAT.exr OUT.npz [Z]      Z: the depth of an image without a Z channel

Saves the version, the seconds deepen took, the sample counts as a (height, width) array
and per channel every sample in pixel order (row by row, each pixel's samples in order), as
float32.
"""

import sys
import time

import numpy as np


def main(argv):
    import OpenImageIO as oiio

    source, target = argv[0], argv[1]
    flat = oiio.ImageBuf(source)
    if not flat.read(force=True):
        raise RuntimeError(flat.geterror())
    start = time.perf_counter()
    deep = oiio.ImageBufAlgo.deepen(flat, float(argv[2])) if len(argv) > 2 else oiio.ImageBufAlgo.deepen(flat)
    seconds = time.perf_counter() - start
    if deep.has_error or not deep.spec().deep:
        raise RuntimeError(f"deepen gave no deep image: {deep.geterror()}")
    spec, d = deep.spec(), deep.deepdata()
    counts = np.array([d.samples(p) for p in range(d.pixels)], dtype=np.uint32)
    held = np.flatnonzero(counts)
    out = {
        "version": np.array(oiio.VERSION_STRING),
        "seconds": np.array(seconds),
        "counts": counts.reshape(spec.height, spec.width),
    }
    for c, name in enumerate(spec.channelnames):
        values = [d.deep_value(int(p), c, s) for p in held for s in range(int(counts[p]))]
        out[f"channel|{name}"] = np.array(values, dtype=np.float32)
    np.savez(target, **out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
