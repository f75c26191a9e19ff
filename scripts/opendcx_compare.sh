#!/usr/bin/env bash
# deepcut's per-subpixel flatten beside OpenDCX's own (DeepPixel::flatten), case by case
# (scripts/opendcx/compare.cpp). OpenDCX 2.2.2 targets OpenEXR 2.2; this builds the three
# sources its flattener needs against OpenEXR 3 / Imath 3 with two shims (half.h and
# ImathMatrix.h moved to Imath) and -fpermissive (a static float member initialised in its
# class), which is all it takes with Debian 12's OpenEXR 3.1.
#
#   bash scripts/opendcx_compare.sh OPENDCX      (a checkout or a bare git dir of
#                                                  dreamworksanimation/opendcx, or a folder
#                                                  holding its opendcx/ sources)
#
# Exits non-zero when a case agrees or differs other than compare.cpp expects.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
SRC="${1:?usage: opendcx_compare.sh OPENDCX_SOURCE}"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-build/cargo}"
cargo build --release --locked -p deepcut
T="$(mktemp -d)"
trap 'rm -rf "$T"' EXIT
FILES="DcxAPI.h DcxChannelAlias.h DcxChannelContext.h DcxChannelDefs.h DcxChannelSet.cpp
       DcxChannelSet.h DcxDeepFlags.h DcxDeepPixel.cpp DcxDeepPixel.h DcxImageFormat.cpp
       DcxImageFormat.h DcxPixel.h DcxSpMask.h version.h"
for f in $FILES; do
  if [ -f "$SRC/opendcx/$f" ]; then cp "$SRC/opendcx/$f" "$T/$f"
  elif [ -f "$SRC/$f" ]; then cp "$SRC/$f" "$T/$f"
  else git -C "$SRC" show "HEAD:opendcx/$f" > "$T/$f"; fi
done
mkdir -p "$T/shim/OpenEXR"
echo '#include <Imath/half.h>' > "$T/shim/OpenEXR/half.h"
echo '#include <Imath/ImathMatrix.h>' > "$T/shim/OpenEXR/ImathMatrix.h"
for h in ImfBoxAttribute ImfHeader ImfPixelType ImfStringAttribute; do
  echo "#include </usr/include/OpenEXR/$h.h>" > "$T/shim/OpenEXR/$h.h"
done
FLAGS="-std=c++17 -O1 -fpermissive -w -I$T -I$T/shim -I/usr/include/OpenEXR -I/usr/include/Imath -Iinclude"
g++ $FLAGS "$T/DcxDeepPixel.cpp" "$T/DcxChannelSet.cpp" "$T/DcxImageFormat.cpp" \
  scripts/opendcx/compare.cpp "$CARGO_TARGET_DIR/release/libdeepcut.a" \
  -lOpenEXR -lImath -lpthread -ldl -lm -o "$T/compare"
"$T/compare"
