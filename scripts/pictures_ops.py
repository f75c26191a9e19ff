"""The pictures of docs/operations.md, made with the deepcut command from the shared LowRes
scene and the demo scene, each a row of panels over a dark grey background, sRGB, 8 bits:

  docs/images/deepen.png     Balls flattened | made deep again, merged with Leaves and Trunks |
                             a flat grey card made a volume 300 deep at z = 300, merged in
  docs/images/transform.png  the scene merged | Balls moved by (-120.5, 30.25) pixels |
                             Balls pushed 250 back in depth, behind the leaves
  docs/images/grade.png      the scene merged | graded by depth (cool and grey from 350, a ramp
                             of 150 in front) | the same grade weighted by a left-to-right ramp
  docs/images/keymix.png     A: the scene | B: the scene graded | keymix by a soft disc
                             (A inside, B outside)
  docs/images/points.png     the demo scene merged, as its camera sees it | its samples as world
                             points (the PLY of deepcut points) seen from 50 degrees round the
                             vertical | from above

    python3 scripts/pictures_ops.py [--cli deepcut] [--data ../shared/data] [--out docs/images]

It imports the package from python/ (DEEPCUT_LIBRARY: the built library, default
$CARGO_TARGET_DIR/release/libdeepcut.so) and needs NumPy only; scripts/pictures.sh runs it.
"""

import argparse
import os
import struct
import subprocess
import sys
import tempfile
import zlib
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
TARGET = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "build" / "cargo"))
os.environ.setdefault("DEEPCUT_LIBRARY", str(TARGET / "release" / "libdeepcut.so"))
sys.path.insert(0, str(ROOT / "python"))
import deepcut  # noqa: E402

BACKGROUND = 0.12
PAD = 4


def run(*args):
    r = subprocess.run([str(a) for a in args], capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(map(str, args))} exited {r.returncode}:\n{r.stderr}")


def framed(path, frame):
    """The flat file `path` as (height, width, 4) linear RGBA over `frame` (width, height), its
    data window placed in it; outside, nothing."""
    flat = deepcut.read_flat(path)
    x0, y0, x1, y1 = flat.window
    w, h = frame
    out = np.zeros((h, w, 4), np.float64)
    for k, c in enumerate("RGBA"):
        v = flat.channel(c) if c in flat.channel_names else np.zeros((y1 - y0 + 1, x1 - x0 + 1))
        xa, ya, xb, yb = max(x0, 0), max(y0, 0), min(x1, w - 1), min(y1, h - 1)
        out[ya : yb + 1, xa : xb + 1, k] = v[ya - y0 : yb - y0 + 1, xa - x0 : xb - x0 + 1]
    return out


def box_weights(n_in, n_out):
    """(n_out, n_in): each output pixel the mean of the input it covers."""
    edges = np.linspace(0.0, n_in, n_out + 1)
    lo, hi = edges[:-1, None], edges[1:, None]
    i = np.arange(n_in)[None, :]
    overlap = np.clip(np.minimum(hi, i + 1) - np.maximum(lo, i), 0.0, None)
    return overlap / overlap.sum(axis=1, keepdims=True)


def panel(rgba, size):
    """`rgba` over the background, resized to `size` (width, height), as linear RGB."""
    rgb = rgba[..., :3] + BACKGROUND * (1.0 - rgba[..., 3:4])
    wy, wx = box_weights(rgb.shape[0], size[1]), box_weights(rgb.shape[1], size[0])
    return np.stack([wy @ rgb[..., k] @ wx.T for k in range(3)], axis=-1)


def srgb(v):
    v = np.clip(v, 0.0, 1.0)
    return np.where(v <= 0.0031308, 12.92 * v, 1.055 * np.power(v, 1 / 2.4) - 0.055)


def write_png(path, panels):
    """Panels side by side, PAD pixels of background between, as an 8-bit sRGB PNG."""
    h = max(p.shape[0] for p in panels)
    gap = np.full((h, PAD, 3), BACKGROUND)
    row = [panels[0]]
    for p in panels[1:]:
        row += [gap, p]
    img = np.round(srgb(np.concatenate(row, axis=1)) * 255.0).astype(np.uint8)
    raw = b"".join(b"\0" + img[y].tobytes() for y in range(img.shape[0]))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    header = struct.pack(">IIBBBBB", img.shape[1], img.shape[0], 8, 2, 0, 0, 0)
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    Path(path).write_bytes(png)
    print(f"wrote {path} ({len(png) // 1024} KiB)")


def mask(path, frame, value):
    """A flat file of one channel `m` over `frame`, value(x, y) at pixel centres."""
    w, h = frame
    y, x = np.mgrid[0:h, 0:w] + 0.5
    deepcut.flat_image({"m": value(x, y).astype(np.float32)}).write(path, half=False)


def lowres(cli, data, out, t):
    folder = data / "openexr-images" / "v2" / "LowResLeftView"
    balls, leaves, trunks = (folder / f"{n}.exr" for n in ("Balls", "Leaves", "Trunks"))
    frame, size = (1024, 576), (384, 216)

    def flat(deep):
        f = t / f"{Path(deep).stem}-flat.exr"
        run(cli, "flatten", deep, "-o", f, "--float", "-q")
        return framed(f, frame)

    def merged(name, *deep):
        d = t / f"{name}.exr"
        run(cli, "merge", *deep, "-o", d, "-q")
        return d

    scene = merged("scene", balls, leaves, trunks)

    # Deepen: Balls flattened (with Z), made deep, merged with the rest; a card as a volume.
    balls_flat = t / "balls-flat.exr"
    run(cli, "flatten", balls, "-o", balls_flat, "--float", "-q")
    deepened = t / "balls-deepened.exr"
    run(cli, "deepen", balls_flat, "-o", deepened, "-q")
    card = t / "card.exr"
    a = np.full((frame[1], frame[0]), 0.8, np.float32)
    deepcut.flat_image({"R": 0.55 * a, "G": 0.6 * a, "B": 0.7 * a, "A": a}).write(card, half=False)
    fog = t / "card-deep.exr"
    run(cli, "deepen", card, "-o", fog, "--z", "300", "--thickness", "300", "-q")
    write_png(
        out / "deepen.png",
        [
            panel(framed(balls_flat, frame), size),
            panel(flat(merged("deepened-scene", deepened, leaves, trunks)), size),
            panel(flat(merged("fogged-scene", deepened, leaves, trunks, fog)), size),
        ],
    )

    # Transform: across the frame by a fraction of a pixel, and back in depth.
    moved = t / "balls-moved.exr"
    run(cli, "transform", balls, "-o", moved, "--translate", "-120.5,30.25", "-q")
    pushed = t / "balls-pushed.exr"
    run(cli, "transform", balls, "-o", pushed, "--depth-offset", "250", "-q")
    scene_flat = flat(scene)
    write_png(
        out / "transform.png",
        [
            panel(scene_flat, size),
            panel(flat(merged("moved-scene", moved, leaves, trunks)), size),
            panel(flat(merged("pushed-scene", pushed, leaves, trunks)), size),
        ],
    )

    # Grade by depth, then weighted by a ramp across the frame.
    night = ["--near", "350", "--near-ramp", "150", "--saturation", "0.2", "--gain", "0.35,0.45,0.8"]
    graded = t / "graded.exr"
    run(cli, "grade", scene, "-o", graded, *night, "-q")
    ramp = t / "ramp.exr"
    mask(ramp, frame, lambda x, y: x / frame[0])
    ramped = t / "graded-ramp.exr"
    run(cli, "grade", scene, "-o", ramped, *night, "--mask", f"{ramp}:m", "-q")
    graded_flat = flat(graded)
    write_png(out / "grade.png", [panel(scene_flat, size), panel(graded_flat, size), panel(flat(ramped), size)])

    # Keymix: the scene inside a soft disc, the graded scene outside.
    disc = t / "disc.exr"
    mask(disc, frame, lambda x, y: np.clip((170.0 - np.hypot(x - 600.0, y - 170.0)) / 40.0, 0.0, 1.0))
    mixed = t / "keymix.exr"
    run(cli, "keymix", scene, graded, "--mask", f"{disc}:m", "-o", mixed, "-q")
    write_png(out / "keymix.png", [panel(scene_flat, size), panel(graded_flat, size), panel(flat(mixed), size)])


def read_ply(path):
    """The vertices of a binary little-endian PLY file of float, uchar and uint properties."""
    data = Path(path).read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    types = {"float": "<f4", "uchar": "u1", "uint": "<u4"}
    fields, count = [], 0
    for line in data[:end].decode().splitlines():
        parts = line.split()
        if parts[:2] == ["element", "vertex"]:
            count = int(parts[2])
        elif parts[:1] == ["property"]:
            fields.append((parts[2], types[parts[1]]))
    return np.frombuffer(data, dtype=np.dtype(fields), count=count, offset=end)


def render_points(v, size, centre, yaw, pitch):
    """Points seen by an orthographic camera turned `yaw` degrees round the vertical and
    `pitch` degrees down, about `centre`, over size x size pixels: each point a 2 x 2 splat of
    its colour and alpha, composited front to back per pixel; linear RGBA."""
    p = np.stack([v["x"], v["y"], v["z"]], axis=1).astype(np.float64) - centre
    cy, sy = np.cos(np.radians(yaw)), np.sin(np.radians(yaw))
    cp, sp = np.cos(np.radians(pitch)), np.sin(np.radians(pitch))
    x = cy * p[:, 0] - sy * p[:, 2]
    z = sy * p[:, 0] + cy * p[:, 2]
    y, z = cp * p[:, 1] - sp * z, sp * p[:, 1] + cp * z
    scale = size / (1.6 * np.abs(np.stack([x, y])).max())
    px, py = x * scale + size / 2, y * scale + size / 2
    colour = np.stack([v["r"], v["g"], v["b"]], axis=1).astype(np.float64)
    alpha = np.clip(v["alpha"].astype(np.float64), 0.0, 1.0 - 1e-6)
    pixel, depth, rgb, a = [], [], [], []
    for dx in (0, 1):
        for dy in (0, 1):
            ix, iy = np.floor(px).astype(int) + dx, np.floor(py).astype(int) + dy
            inside = (ix >= 0) & (ix < size) & (iy >= 0) & (iy < size)
            pixel.append((iy * size + ix)[inside])
            depth.append(z[inside])
            rgb.append(colour[inside])
            a.append(alpha[inside])
    pixel, depth, rgb, a = np.concatenate(pixel), np.concatenate(depth), np.concatenate(rgb), np.concatenate(a)
    order = np.lexsort((depth, pixel))
    pixel, rgb, a = pixel[order], rgb[order], a[order]
    # Front to back per pixel: each point seen through the transmittance of those before it.
    log_t = np.log1p(-a)
    before = np.cumsum(log_t) - log_t
    starts = np.r_[0, np.flatnonzero(np.diff(pixel)) + 1]
    first = np.repeat(before[starts], np.diff(np.r_[starts, pixel.size]))
    weight = np.exp(before - first) * a
    out = np.zeros((size * size, 4))
    for k in range(3):
        out[:, k] = np.bincount(pixel, weights=weight * rgb[:, k], minlength=size * size)
    out[:, 3] = np.bincount(pixel, weights=weight, minlength=size * size)
    return out.reshape(size, size, 4)


def demo(cli, out, t):
    size = 256
    run(cli, "demo", "--out", t / "demo", "--size", size)
    merge = t / "demo" / "merge.exr"
    ply = t / "demo.ply"
    run(cli, "points", merge, "-o", ply, "-q")
    v = read_ply(ply)
    centre = np.array([size / 2, size / 2, 10.15 * size])
    view = (size, size)
    write_png(
        out / "points.png",
        [
            panel(framed(t / "demo" / "merge-flat.exr", view), view),
            panel(render_points(v, size, centre, 50.0, 15.0), view),
            panel(render_points(v, size, centre, 0.0, 89.0), view),
        ],
    )


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cli", default=str(TARGET / "release" / "deepcut"))
    ap.add_argument("--data", default=os.environ.get("DEEPCUT_DATA", str(ROOT.parent / "shared" / "data")))
    ap.add_argument("--out", default=str(ROOT / "docs" / "images"))
    args = ap.parse_args()
    out = Path(args.out)
    with tempfile.TemporaryDirectory() as t:
        lowres(args.cli, Path(args.data), out, Path(t))
        demo(args.cli, out, Path(t))


if __name__ == "__main__":
    main()
