#!/usr/bin/env bash
# OpenEXR's validator from a newer OpenEXR than Debian's 3.1.5 (whose checkOpenEXRFile rejects
# every deep tiled file, OpenEXR's own included; fixed in 3.2 and 3.3), over every kind of
# file deepcut writes: builds OpenEXR's libraries (static, no tools or tests) from a source
# tree given here, links cpp_tests/exr_check.cpp against them and runs
# python/tests/test_readers.py with it (DEEPCUT_EXR_CHECK). Checked with OpenEXR 3.3.6 and
# Debian 12's Imath 3.1 and libdeflate 1.14 (apt-get install libdeflate-dev).
#
#   bash scripts/exr_check_newer.sh OPENEXR_SOURCE [build-dir]    (default build-dir: build/)
#
# The test command's build folder (build/, or the one given) must hold its venv and the
# release library and command (bash scripts/test.sh has made them).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT="$(pwd)"
SRC="$(cd "${1:?usage: exr_check_newer.sh OPENEXR_SOURCE [build-dir]}" && pwd)"
BUILD="$(cd "${2:-build}" && pwd)"
OUT="$BUILD/openexr-newer"
JOBS="${DEEPCUT_JOBS:-2}"
mkdir -p "$OUT"
# OpenEXR's top level also compiles its website's examples: not needed for the libraries.
[ -f "$SRC/website/src/CMakeLists.txt" ] || { mkdir -p "$SRC/website/src" && : >"$SRC/website/src/CMakeLists.txt"; }
cmake -S "$SRC" -B "$OUT" -DCMAKE_BUILD_TYPE=Release -DBUILD_SHARED_LIBS=OFF -DBUILD_TESTING=OFF \
  -DOPENEXR_BUILD_TOOLS=OFF -DOPENEXR_BUILD_EXAMPLES=OFF -DOPENEXR_BUILD_PYTHON=OFF \
  -DOPENEXR_INSTALL=OFF -DOPENEXR_INSTALL_PKG_CONFIG=OFF >"$OUT.configure.log"
cmake --build "$OUT" -j "$JOBS" --target OpenEXRUtil
# The headers as an install lays them out (OpenEXR/...), from the source and the build.
INC="$OUT/include/OpenEXR"
mkdir -p "$INC"
cp "$SRC"/src/lib/{OpenEXRUtil,OpenEXR,Iex,IlmThread,OpenEXRCore}/*.h "$OUT"/cmake/*.h "$INC"/
L="$OUT/src/lib"
g++ -std=c++17 -O2 -I"$OUT/include" -I"$INC" -I/usr/include/Imath "$ROOT/cpp_tests/exr_check.cpp" \
  "$L"/OpenEXRUtil/libOpenEXRUtil-*.a "$L"/OpenEXR/libOpenEXR-*.a "$L"/IlmThread/libIlmThread-*.a \
  "$L"/Iex/libIex-*.a "$L"/OpenEXRCore/libOpenEXRCore-*.a -lImath-3_1 -ldeflate -lpthread \
  -o "$OUT/deepcut_exr_check"
"$OUT/deepcut_exr_check" /dev/null | head -1 || true
export DEEPCUT_EXR_CHECK="$OUT/deepcut_exr_check" DEEPCUT_TOOL_VENVS="$BUILD"
export DEEPCUT_CLI="${DEEPCUT_CLI:-$BUILD/cargo/release/deepcut}"
(cd "$BUILD" && "$BUILD/venv/bin/python" -m pytest -q -s -p no:cacheprovider \
  "$ROOT/python/tests/test_readers.py" -k validator)
