#!/usr/bin/env bash
# deepcut's per-subpixel flatten beside OpenDCX's own (DeepPixel::flatten), case by case, and
# on a deep file deepcut wrote, read by OpenDCX's reader (scripts/opendcx/compare.cpp).
# OpenDCX 2.2.2 targets OpenEXR 2.2; this builds its sources but the transform against
# OpenEXR 3 / Imath 3 with shims (half.h and ImathMatrix.h moved to Imath) and -fpermissive
# (a static float member initialised in its class), which is all it takes with Debian 12's
# OpenEXR 3.1 (the transform would need a third shim, ImathPlatform.h, and is not used).
#
#   bash scripts/opendcx_compare.sh OPENDCX      (a checkout or a bare git dir of
#                                                  dreamworksanimation/opendcx, or a copy of
#                                                  its opendcx/ folder)
#
# Exits non-zero when a case agrees or differs other than compare.cpp expects, or a pixel of
# the file differs by more than 1e-5.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
SRC="${1:?usage: opendcx_compare.sh OPENDCX_SOURCE}"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-build/cargo}"
cargo build --release --locked -p deepcut
T="$(mktemp -d)"
trap 'rm -rf "$T"' EXIT
# OpenDCX's sources: its DeepPixel flattener and its deep image reader (not its transform).
SOURCES="DcxChannelSet DcxDeepPixel DcxImageFormat DcxDeepTile DcxDeepImageTile DcxPixelTile"
mkdir -p "$T/src"
if [ -d "$SRC/opendcx" ] && [ -f "$SRC/opendcx/DcxDeepPixel.cpp" ]; then cp "$SRC"/opendcx/*.h "$SRC"/opendcx/*.cpp "$T/src/"
elif [ -f "$SRC/DcxDeepPixel.cpp" ]; then cp "$SRC"/*.h "$SRC"/*.cpp "$T/src/"
else git -C "$SRC" archive HEAD opendcx | tar -x -C "$T" && cp "$T"/opendcx/* "$T/src/"; fi
mkdir -p "$T/shim/OpenEXR"
echo '#include <Imath/half.h>' > "$T/shim/OpenEXR/half.h"
echo '#include <Imath/ImathMatrix.h>' > "$T/shim/OpenEXR/ImathMatrix.h"
for h in ImfBoxAttribute ImfHeader ImfPixelType ImfStringAttribute; do
  echo "#include </usr/include/OpenEXR/$h.h>" > "$T/shim/OpenEXR/$h.h"
done
FLAGS="-std=c++17 -O1 -fpermissive -w -I$T/src -I$T/shim -I/usr/include/OpenEXR -I/usr/include/Imath -Iinclude"
g++ $FLAGS $(for s in $SOURCES; do echo "$T/src/$s.cpp"; done) \
  scripts/opendcx/compare.cpp "$CARGO_TARGET_DIR/release/libdeepcut.a" \
  $(pkg-config --libs OpenEXR Imath) -lpthread -ldl -lm -o "$T/compare"
"$T/compare"
# A real file: the anti-aliased edge scene's passes with masks merged deep by deepcut
# (examples/subpixel_edges.rs), read back through OpenDCX's own reader.
cargo run --release --locked --example subpixel_edges -- "$T/edges" > /dev/null
"$T/compare" "$T/edges/masked_merge.exr"
