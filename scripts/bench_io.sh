#!/usr/bin/env bash
# Deep EXR read/write speed, OpenEXR against deepcut (cpp_tests/bench_io.cpp), on the
# LowResLeftView scene and OpenEXR's deep-ID test images; prints a markdown table.
#
#   bash scripts/bench_io.sh [build-dir]      (default: build/, or $DEEPCUT_BUILD_DIR)
#
# Environment: DEEPCUT_DATA (default ../shared/data), BENCH_THREADS (default: every core),
# BENCH_REPS (default 5), DEEPCUT_JOBS (build jobs, default 2).
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT="$(pwd)"
BUILD_DIR="${1:-${DEEPCUT_BUILD_DIR:-build}}"
DATA="${DEEPCUT_DATA:-$ROOT/../shared/data}"
JOBS="${DEEPCUT_JOBS:-2}"
THREADS="${BENCH_THREADS:-$(nproc)}"
REPS="${BENCH_REPS:-5}"

if [ ! -f "$BUILD_DIR/CMakeCache.txt" ]; then
  cmake -S "$ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release
fi
cmake --build "$BUILD_DIR" --target bench_io -j "$JOBS"

FILES=()
for f in "$DATA"/openexr-images/v2/LowResLeftView/{Balls,Leaves,Trunks}.exr "$DATA"/openexr-test-images/*.deep.exr; do
  [ -f "$f" ] && FILES+=("$f")
done
if ((${#FILES[@]} == 0)); then
  echo "no deep files under $DATA (set DEEPCUT_DATA)" >&2
  exit 1
fi
"$BUILD_DIR/cpp_tests/bench_io" --threads "$THREADS" --reps "$REPS" "${FILES[@]}"
