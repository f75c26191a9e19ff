#!/usr/bin/env bash
# The README's pictures, from the shared data with the deepcut command and oiiotool:
#   docs/images/select_mattes.png  objectid.deep.exr flattened | matte of circle/* | of blob/*
#   docs/images/slice_balls.png    Balls.exr flattened | slice [0, 160) | slice [160, 1000)
#   docs/images/subpixel_edges.png the edge scene of tests/subpixel_edges.rs (no data needed):
#                                  reference | zoom on the edge: plain deep merge, its error x8,
#                                  merge per subpixel, its error x8
# Each over a dark grey background, sRGB, 8 bits. Then the pictures of docs/operations.md
# (deepen, transform, grade, keymix, points), made by scripts/pictures_ops.py with NumPy.
#
#   bash scripts/pictures.sh        (DEEPCUT_DATA: the data folder, default ../shared/data)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
DATA="${DEEPCUT_DATA:-../shared/data}"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-build/cargo}"
cargo build --release --locked -p deepcut -p deepcut-cli   # the command, and the library Python loads
DC="$CARGO_TARGET_DIR/release/deepcut"
T="$(mktemp -d)"
trap 'rm -rf "$T"' EXIT
OBJ="$DATA/openexr-test-images/objectid.deep.exr"
BALLS="$DATA/openexr-images/v2/LowResLeftView/Balls.exr"

"$DC" flatten "$OBJ" -o "$T/all.exr" -q
"$DC" select "$OBJ" --name 'circle/*' -o "$T/circles.exr" -q
"$DC" select "$OBJ" --name 'blob/*' -o "$T/blobs.exr" -q
for f in all circles blobs; do
  oiiotool "$T/$f.exr" --ch R,G,B,A --pattern constant:color=0.12,0.12,0.12,1 256x256 4 --over \
    --ch R,G,B -o "$T/${f}_bg.exr"
done
oiiotool --nosoftwareattrib "$T/all_bg.exr" "$T/circles_bg.exr" "$T/blobs_bg.exr" --mosaic:pad=4 3x1 \
  --colorconvert linear sRGB -d uint8 -o docs/images/select_mattes.png

"$DC" flatten "$BALLS" -o "$T/balls.exr" -q
"$DC" slice "$BALLS" --near 0 --far 160 -o "$T/near_deep.exr" --flat "$T/near.exr" -q
"$DC" slice "$BALLS" --near 160 --far 1000 -o "$T/far_deep.exr" --flat "$T/far.exr" -q
for f in balls near far; do
  oiiotool "$T/$f.exr" --ch R,G,B,A --croptofull --pattern constant:color=0.12,0.12,0.12,1 1024x576 4 \
    --over --ch R,G,B --resize 384x216 -o "$T/${f}_bg.exr"
done
oiiotool --nosoftwareattrib "$T/balls_bg.exr" "$T/near_bg.exr" "$T/far_bg.exr" --mosaic:pad=4 3x1 \
  --colorconvert linear sRGB -d uint8 -o docs/images/slice_balls.png
cargo run --release --locked --example subpixel_edges -- "$T/edges"
E="$T/edges"
for f in reference plain plain_error subpixel subpixel_error; do
  oiiotool "$E/$f.exr" --ch R,G,B,A --pattern constant:color=0.12,0.12,0.12,1 128x96 4 --over \
    --ch R,G,B -o "$E/${f}_bg.exr"
  oiiotool "$E/${f}_bg.exr" --cut 32x24+62+18 --resize:filter=box 256x192 -o "$E/${f}_zoom.exr"
done
oiiotool "$E/reference_bg.exr" --resize:filter=box 256x192 -o "$E/reference_full.exr"
oiiotool --nosoftwareattrib "$E/reference_full.exr" "$E/plain_zoom.exr" "$E/plain_error_zoom.exr" \
  "$E/subpixel_zoom.exr" "$E/subpixel_error_zoom.exr" --mosaic:pad=4 5x1 \
  --colorconvert linear sRGB -d uint8 -o docs/images/subpixel_edges.png
echo "wrote docs/images/select_mattes.png docs/images/slice_balls.png docs/images/subpixel_edges.png"
# Debian's python3, where apt put NumPy, unless DEEPCUT_PYTHON says otherwise.
PYTHON="${DEEPCUT_PYTHON:-$(command -v /usr/bin/python3 || command -v python3)}"
DEEPCUT_LIBRARY="$CARGO_TARGET_DIR/release/libdeepcut.so" "$PYTHON" scripts/pictures_ops.py --cli "$DC" --data "$DATA"
