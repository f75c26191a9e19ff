"""Reads EXR files with another library and saves what it read, for test_readers.py to compare
sample for sample with what deepcut wrote. Runs in whatever Python has the reader: today's
wheels (the peers venv of tool_venvs.py) or Debian's OpenImageIO 2.4.

    python peer_read.py READER OUT.npz FILE...      READER: openexr or oiio

For every file and part it saves, under "FILE|PART|...": the part's kind ("deep" or "flat"),
its channels' stored types (half, float, uint), and per channel the values: for deep parts
every sample in pixel order (row by row over the data window, each pixel's samples in file
order) with the sample counts as a (height, width) array; for flat parts a (height, width)
array. Half and float values are float32 (exact for half), uint values uint32. A file the
reader refuses is saved as "FILE|error" with the reader's message.
"""

import sys

import numpy as np


def _kind_name(dtype):
    return {np.dtype(np.float16): "half", np.dtype(np.float32): "float", np.dtype(np.uint32): "uint"}[np.dtype(dtype)]


def _value(a):
    """Half and float as float32 (exact), uint as uint32."""
    a = np.asarray(a)
    return a.astype(np.uint32) if a.dtype == np.uint32 else a.astype(np.float32)


def read_openexr(path, out):
    import OpenEXR

    f = OpenEXR.File(path, separate_channels=True)
    for k, part in enumerate(f.parts):
        deep = "deep" in str(part.type())
        out[f"{path}|{k}|kind"] = np.array("deep" if deep else "flat")
        out[f"{path}|{k}|name"] = np.array(part.name() or "")
        types = {}
        for name, channel in part.channels.items():
            px = channel.pixels
            if deep:
                cells = list(px.flat)
                counts = np.array([0 if c is None else len(c) for c in cells], dtype=np.uint32)
                present = [c for c in cells if c is not None and len(c)]
                dtype = present[0].dtype if present else None
                values = np.concatenate(present) if present else np.zeros(0, np.float32)
                out[f"{path}|{k}|counts"] = counts.reshape(px.shape)
                out[f"{path}|{k}|{name}"] = _value(values)
                types[name] = _kind_name(dtype) if dtype is not None else "?"
            else:
                out[f"{path}|{k}|{name}"] = _value(px)
                types[name] = _kind_name(px.dtype)
        out[f"{path}|{k}|types"] = np.array(sorted(f"{n}:{t}" for n, t in types.items()))


def read_oiio(path, out):
    import OpenImageIO as oiio

    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise RuntimeError(oiio.geterror())
    parts = 0
    while inp.seek_subimage(parts, 0):
        parts += 1
    inp.close()
    for k in range(parts):
        buf = oiio.ImageBuf(path, k, 0)
        if not buf.read(subimage=k, miplevel=0, force=True):
            raise RuntimeError(buf.geterror())
        spec = buf.spec()
        names = list(spec.channelnames)
        out[f"{path}|{k}|name"] = np.array(spec.getattribute("name") or "")
        types = {}
        if spec.deep:
            out[f"{path}|{k}|kind"] = np.array("deep")
            d = buf.deepdata()
            h, w = spec.height, spec.width
            counts = np.array([d.samples(p) for p in range(d.pixels)], dtype=np.uint32)
            out[f"{path}|{k}|counts"] = counts.reshape(h, w)
            for c, name in enumerate(names):
                t = d.channeltype(c)
                uint = t == oiio.UINT
                get = d.deep_value_uint if uint else d.deep_value
                values = [get(p, c, s) for p in range(d.pixels) for s in range(int(counts[p]))]
                out[f"{path}|{k}|{name}"] = np.array(values, dtype=np.uint32 if uint else np.float32)
                types[name] = "uint" if uint else ("half" if t == oiio.HALF else "float")
        else:
            out[f"{path}|{k}|kind"] = np.array("flat")
            # Channel by channel from the file, in the types the file says (an ImageBuf holds
            # mixed channels as float, which rounds UINT ids above 2^24, and OpenImageIO 2.4's
            # says they are all float).
            inp = oiio.ImageInput.open(path)
            if not inp.seek_subimage(k, 0):
                raise RuntimeError(inp.geterror())
            file_spec = inp.spec()
            formats = list(file_spec.channelformats) or [file_spec.format] * len(names)
            assert list(file_spec.channelnames) == names
            for c, name in enumerate(names):
                t = formats[c]
                uint = t == oiio.UINT
                px = inp.read_image(k, 0, c, c + 1, oiio.UINT if uint else oiio.FLOAT)
                if px is None:
                    raise RuntimeError(inp.geterror())
                out[f"{path}|{k}|{name}"] = np.asarray(px).reshape(spec.height, spec.width)
                types[name] = "uint" if uint else ("half" if t == oiio.HALF else "float")
            inp.close()
        out[f"{path}|{k}|types"] = np.array(sorted(f"{n}:{t}" for n, t in types.items()))


def version(reader):
    if reader == "openexr":
        import OpenEXR

        return f"OpenEXR {OpenEXR.__version__}"
    import OpenImageIO as oiio

    return f"OpenImageIO {oiio.VERSION_STRING}"


def main(argv):
    reader, target, files = argv[0], argv[1], argv[2:]
    read = {"openexr": read_openexr, "oiio": read_oiio}[reader]
    out = {"version": np.array(version(reader))}
    for path in files:
        try:
            read(path, out)
        except Exception as e:  # a refusal is a result, reported by the test
            out[f"{path}|error"] = np.array(f"{type(e).__name__}: {e}")
    np.savez(target, **out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
