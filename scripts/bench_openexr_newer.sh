#!/usr/bin/env bash
# deepcut against a newer OpenEXR than Debian's, in C++: cpp_tests/bench_io.cpp (deep reads,
# ZIPS writes, flat ZIP writes, and CompositeDeepScanLine over the LowRes set read from its
# files against deepcut's read + merge_flat) built twice, against Debian's OpenEXR 3.1 (the
# CMake target) and against an OpenEXR built here from a source tree with Debian's Imath and
# libdeflate (scripts/lib/openexr_newer.sh; checked with 3.3.6); the two run one after the
# other on the same files and threads, and each prints its table, named by its version.
#
#   bash scripts/bench_openexr_newer.sh OPENEXR_SOURCE [build-dir]   (default build-dir: build/)
#
# Environment: DEEPCUT_DATA (default ../shared/data), BENCH_THREADS (default: every core),
# BENCH_REPS (default 7), DEEPCUT_JOBS (build jobs, default 2).
set -euo pipefail
# The tables alone on stdout; the builds' lines go to stderr.
exec 3>&1 1>&2
cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT="$(pwd)"
SRC="$(cd "${1:?usage: bench_openexr_newer.sh OPENEXR_SOURCE [build-dir]}" && pwd)"
BUILD="${2:-build}"
DATA="${DEEPCUT_DATA:-$ROOT/../shared/data}"
THREADS="${BENCH_THREADS:-$(nproc)}"
REPS="${BENCH_REPS:-7}"
JOBS="${DEEPCUT_JOBS:-2}"
if [ ! -f "$BUILD/CMakeCache.txt" ]; then
  cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release
fi
cmake --build "$BUILD" --target bench_io -j "$JOBS"
BUILD="$(cd "$BUILD" && pwd)"
LIB="$(find "$BUILD" -path '*/release/libdeepcut.a' | head -1)"
[ -n "$LIB" ] || { echo "no release libdeepcut.a under $BUILD" >&2; exit 1; }

source "$ROOT/scripts/lib/openexr_newer.sh"
openexr_newer "$SRC" "$BUILD/openexr-newer"
NEWER="$BUILD/openexr-newer/bench_io"
g++ -std=c++17 -O2 -Wall -Wextra -I"$ROOT/include" $OPENEXR_NEWER_CFLAGS "$ROOT/cpp_tests/bench_io.cpp" \
  "$LIB" $OPENEXR_NEWER_LIBS -ldl -lm -o "$NEWER"

L="$DATA/openexr-images/v2/LowResLeftView"
SET=("$L/Balls.exr" "$L/Leaves.exr" "$L/Trunks.exr")
for f in "${SET[@]}"; do
  [ -f "$f" ] || { echo "the LowRes set is not under $DATA (set DEEPCUT_DATA)" >&2; exit 1; }
done
FILES=("${SET[@]}")
for f in "$DATA"/openexr-test-images/*.deep.exr; do [ -f "$f" ] && FILES+=("$f"); done
for bin in "$BUILD/cpp_tests/bench_io" "$NEWER"; do
  echo >&3
  "$bin" --threads "$THREADS" --reps "$REPS" --composite "${SET[@]}" -- "${FILES[@]}" >&3
done
