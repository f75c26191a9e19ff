#!/usr/bin/env bash
# deepcut against OpenImageIO and OpenEXR, speed against error (cpp_tests/bench/): builds
# bench_composite and the deepcut command, times the command against oiiotool (Debian's 2.4 and
# the `openimageio` wheel's 3.x, in a venv made once by scripts/peers_venv.sh) as whole
# processes (scripts/whole_process.py), runs bench_composite once (every in-process case in one
# process), the stages bench (each stage of the file commands beside its floor), the readers
# bench (OpenEXR 3.5 and OpenImageIO 3.x reading the same deep files in Python) and the
# in-process bench into the caller's own array (scripts/bench_inprocess.py), writes
# bench/results/ (results.md, results.csv, results.json, whole_process.json, stages.md,
# readers.md, inprocess.md, PNG plots) and prints the tables. With OPENEXR_SOURCE (an OpenEXR
# source tree, 3.2 or later) it also times Debian's OpenEXR and that one's C++ reads, writes
# and CompositeDeepScanLine against deepcut (scripts/bench_openexr_newer.sh: openexr_io.md).
#
#   bash scripts/bench.sh [build-dir]      (default: build/, or $DEEPCUT_BUILD_DIR)
#
# Environment: DEEPCUT_DATA (default ../shared/data), BENCH_THREADS (default: every core),
# BENCH_REPS (default 3), BENCH_WHOLE_RUNS (whole-process runs of each command, default 9),
# BENCH_QUICK=1 (small sizes, 1 repetition, 5 whole-process runs), BENCH_OUT (default
# bench/results), DEEPCUT_JOBS (build jobs, default 2).
# The plots need Debian's python3-matplotlib and the whole-process comparison its
# openimageio-tools (oiiotool); they are installed with apt-get when missing.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT="$(pwd)"
BUILD_DIR="${1:-${DEEPCUT_BUILD_DIR:-build}}"
DATA="${DEEPCUT_DATA:-$ROOT/../shared/data}"
JOBS="${DEEPCUT_JOBS:-2}"
THREADS="${BENCH_THREADS:-$(nproc)}"
REPS="${BENCH_REPS:-3}"
WHOLE_RUNS="${BENCH_WHOLE_RUNS:-9}"
OUT="${BENCH_OUT:-$ROOT/bench/results}"
ARGS=()
if [ "${BENCH_QUICK:-0}" = 1 ]; then
  ARGS+=(--quick)
  REPS=1
  WHOLE_RUNS="${BENCH_WHOLE_RUNS:-5}"
fi

# A Debian package, installed when `check` fails.
need() {
  local check="$1" package="$2" why="$3"
  if ! eval "$check" > /dev/null 2>&1; then
    echo "installing $package (Debian package) for $why" >&2
    local sudo=()
    if [ "$(id -u)" != 0 ]; then sudo=(sudo); fi
    "${sudo[@]}" apt-get install -y "$package" > /dev/null
  fi
}

# Configure every time (quick when nothing changed): a build folder made before the
# benchmark's sources existed does not know its target otherwise. The command is built in the
# library's cargo run, so that the library, the command and the Python benches' libdeepcut.so
# below are one compile (apart, the command's crates change the library's features).
if [ ! -f "$BUILD_DIR/CMakeCache.txt" ]; then
  cmake -S "$ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DDEEPCUT_BUILD_COMMAND=ON
else
  cmake -S "$ROOT" -B "$BUILD_DIR" -DDEEPCUT_BUILD_COMMAND=ON
fi
cmake --build "$BUILD_DIR" --target bench_composite -j "$JOBS"

# The deepcut command from this checkout, in the cargo folder the CMake build uses.
CARGO_DIR="$(sed -n 's/^DEEPCUT_CARGO_TARGET_DIR:PATH=//p' "$BUILD_DIR/CMakeCache.txt")"
CARGO_DIR="${CARGO_DIR:-$BUILD_DIR/cargo}"
CARGO_TARGET_DIR="$CARGO_DIR" cargo build --release --locked --bin deepcut -j "$JOBS" \
  --manifest-path "$ROOT/Cargo.toml"
DEEPCUT="$CARGO_DIR/release/deepcut"
REVISION="$(git -C "$ROOT" rev-parse --short HEAD 2> /dev/null || echo unknown)"
if [ -n "$(git -C "$ROOT" status --porcelain --untracked-files=no -- src Cargo.toml Cargo.lock 2> /dev/null)" ]; then
  REVISION="$REVISION with uncommitted changes"
fi

mkdir -p "$OUT"
need "command -v oiiotool" openimageio-tools "the whole-process comparison (oiiotool)"
# Today's oiiotool beside Debian's, from the `openimageio` wheel in a venv made once.
PEERS="$(bash "$ROOT/scripts/peers_venv.sh")"
start=$(date +%s)
/usr/bin/python3 "$ROOT/scripts/whole_process.py" --deepcut "$DEEPCUT" --data "$DATA" --threads "$THREADS" \
  --oiiotool "$(command -v oiiotool)" --oiiotool "$PEERS/bin/oiiotool" \
  --runs "$WHOLE_RUNS" --revision "$REVISION" --out "$OUT/whole_process.json"
echo "whole-process comparison took $(( $(date +%s) - start )) s" >&2

start=$(date +%s)
"$BUILD_DIR/cpp_tests/bench_composite" --threads "$THREADS" --reps "$REPS" --data "$DATA" --out "$OUT" \
  --whole-process "$OUT/whole_process.json" "${ARGS[@]}" > /dev/null
echo "bench_composite took $(( $(date +%s) - start )) s" >&2

need "/usr/bin/python3 -c 'import matplotlib'" python3-matplotlib "the plots"
/usr/bin/python3 "$ROOT/scripts/plot_bench.py" "$OUT"
# Each stage of the file commands beside its floor, with both oiiotools on the same jobs.
CARGO_TARGET_DIR="$CARGO_DIR" cargo bench --locked -p deepcut-cli --bench stages \
  --manifest-path "$ROOT/Cargo.toml" -- --threads "$THREADS" --runs "$WHOLE_RUNS" \
  --oiiotool "$(command -v oiiotool)" --oiiotool "$PEERS/bin/oiiotool" --out "$OUT/stages.md" > /dev/null
# Reading the same deep files in process: OpenEXR 3.5's and OpenImageIO 3.x's Python modules.
CARGO_TARGET_DIR="$CARGO_DIR" cargo build --release --locked -p deepcut -p deepcut-cli \
  --manifest-path "$ROOT/Cargo.toml"
"$PEERS/bin/python" "$ROOT/scripts/bench_readers.py" --library "$CARGO_DIR/release/libdeepcut.so" \
  --data "$DATA" --threads "$THREADS" --out "$OUT/readers.md" > /dev/null
# Into the output the caller already has: OpenImageIO 3.x against deepcut's *_into calls
# writing into a preallocated NumPy array, in the same venv (deepcut installed into it).
/usr/bin/python3 "$ROOT/scripts/bench_inprocess.py" --venv "$PEERS" --library "$CARGO_DIR/release/libdeepcut.so" \
  --data "$DATA" --threads "$THREADS" --out "$OUT/inprocess.md" > /dev/null
TABLES=("$OUT/results.md" "$OUT/stages.md" "$OUT/readers.md" "$OUT/inprocess.md")
if [ -n "${OPENEXR_SOURCE:-}" ]; then
  bash "$ROOT/scripts/bench_openexr_newer.sh" "$OPENEXR_SOURCE" "$BUILD_DIR" > "$OUT/openexr_io.md"
  TABLES+=("$OUT/openexr_io.md")
fi
cat "${TABLES[@]}"
