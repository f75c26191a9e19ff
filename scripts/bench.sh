#!/usr/bin/env bash
# deepcut against OpenImageIO and OpenEXR, speed against error (cpp_tests/bench/): builds
# bench_composite, runs it once (every case in one process), writes bench/results/
# (results.md, results.csv, results.json, PNG plots) and prints the table.
#
#   bash scripts/bench.sh [build-dir]      (default: build/, or $DEEPCUT_BUILD_DIR)
#
# Environment: DEEPCUT_DATA (default ../shared/data), BENCH_THREADS (default: every core),
# BENCH_REPS (default 3), BENCH_QUICK=1 (small sizes, 1 repetition), BENCH_OUT (default
# bench/results), DEEPCUT_JOBS (build jobs, default 2).
# The plots need Debian's python3-matplotlib; it is installed with apt-get when missing.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT="$(pwd)"
BUILD_DIR="${1:-${DEEPCUT_BUILD_DIR:-build}}"
DATA="${DEEPCUT_DATA:-$ROOT/../shared/data}"
JOBS="${DEEPCUT_JOBS:-2}"
THREADS="${BENCH_THREADS:-$(nproc)}"
REPS="${BENCH_REPS:-3}"
OUT="${BENCH_OUT:-$ROOT/bench/results}"
ARGS=()
if [ "${BENCH_QUICK:-0}" = 1 ]; then
  ARGS+=(--quick)
  REPS=1
fi

# Configure every time (quick when nothing changed): a build folder made before the
# benchmark's sources existed does not know its target otherwise.
if [ ! -f "$BUILD_DIR/CMakeCache.txt" ]; then
  cmake -S "$ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release
else
  cmake -S "$ROOT" -B "$BUILD_DIR"
fi
cmake --build "$BUILD_DIR" --target bench_composite -j "$JOBS"

mkdir -p "$OUT"
start=$(date +%s)
"$BUILD_DIR/cpp_tests/bench_composite" --threads "$THREADS" --reps "$REPS" --data "$DATA" --out "$OUT" \
  "${ARGS[@]}" > /dev/null
echo "bench_composite took $(( $(date +%s) - start )) s" >&2

if ! /usr/bin/python3 -c 'import matplotlib' 2> /dev/null; then
  echo "installing python3-matplotlib (Debian package) for the plots" >&2
  if [ "$(id -u)" = 0 ]; then
    apt-get install -y python3-matplotlib > /dev/null
  else
    sudo apt-get install -y python3-matplotlib > /dev/null
  fi
fi
/usr/bin/python3 "$ROOT/scripts/plot_bench.py" "$OUT"
cat "$OUT/results.md"
