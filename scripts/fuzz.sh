#!/usr/bin/env bash
# Fuzzes one target of fuzz/fuzz_targets for a bounded time, starting from the corpus kept in
# fuzz/corpus/<target> and, for the reader, every deep file of the data folder (the damaged
# ones included); then minimises what it found back into fuzz/corpus/<target>, keeping small
# files only.
#
#   bash scripts/fuzz.sh [seconds] [target]      (default 300, read_deep; or capi_calls)
#
# Environment: DEEPCUT_DATA (default ../shared/data), FUZZ_JOBS (parallel fuzzing jobs,
# default 1), FUZZ_WORK (corpus and artifacts, default a new temporary folder, kept),
# FUZZ_KEEP_BYTES (largest file kept in fuzz/corpus, default 4096; 0 keeps nothing).
# Only the stable toolchain is needed: the nightly-only flags (-Zsanitizer=address) are
# accepted with RUSTC_BOOTSTRAP=1. With cargo-fuzz installed it builds and runs the target;
# without it (no network to install it), cargo builds the target with the flags cargo-fuzz
# passes and the binary is run directly: the same instrumentation and the same libFuzzer.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT="$(pwd)"
SECONDS_TO_RUN="${1:-300}"
TARGET="${2:-read_deep}"
DATA="${DEEPCUT_DATA:-$ROOT/../shared/data}"
JOBS="${FUZZ_JOBS:-1}"
KEEP_BYTES="${FUZZ_KEEP_BYTES:-4096}"
WORK="${FUZZ_WORK:-$(mktemp -d "${TMPDIR:-/tmp}/deepcut-fuzz.XXXXXX")}"
KEPT="$ROOT/fuzz/corpus/$TARGET"
export RUSTC_BOOTSTRAP=1
[ -f "fuzz/fuzz_targets/$TARGET.rs" ] || { echo "no target fuzz/fuzz_targets/$TARGET.rs" >&2; exit 2; }

CORPUS="$WORK/corpus"
ARTIFACTS="$WORK/artifacts"
mkdir -p "$CORPUS" "$ARTIFACTS" "$KEPT"
cp "$KEPT"/* "$CORPUS/" 2>/dev/null || true
# Seeds for the reader: every EXR with the deep flag (version word bit 0x800) or named
# *.deep.exr, and everything in Damaged/ (files built to crash readers).
seeds=0
if [ "$TARGET" = read_deep ] && [ -d "$DATA" ]; then
  while IFS= read -r -d '' f; do
    deep=0
    case "$f" in
      */Damaged/*|*.deep.exr) deep=1 ;;
      *)
        flags="$(od -An -tx1 -j5 -N1 "$f" 2>/dev/null | tr -d ' ')"
        [ -n "$flags" ] && (( (0x$flags & 0x08) != 0 )) && deep=1
        ;;
    esac
    if [ "$deep" = 1 ]; then
      cp "$f" "$CORPUS/$(basename "$f")"
      seeds=$((seeds + 1))
    fi
  done < <(find "$DATA" -type f ! -name '*.txt' ! -name 'README*' ! -name 'COPYING' -print0)
fi
echo "target $TARGET; corpus: $CORPUS ($seeds data seeds, $(ls "$KEPT" | wc -l) kept); artifacts: $ARTIFACTS"

# -max_len: the reader's seeds are up to a few MB; mutating whole files is slow, so let
# libFuzzer work on prefixes up to 1 MiB (headers, offset tables and the first chunks). The
# C ABI target reads descriptors from a few KB.
MAX_LEN=1048576
[ "$TARGET" = capi_calls ] && MAX_LEN=16384
FLAGS=(-rss_limit_mb=2048 -timeout=10 -max_len="$MAX_LEN" -print_final_stats=1)

HOST="$(rustc -vV | sed -n 's/^host: //p')"
# Where both cargo-fuzz and the fallback put the binary.
BIN="$ROOT/fuzz/target/$HOST/release/$TARGET"
if cargo fuzz --version >/dev/null 2>&1; then
  cargo fuzz --version
  cd "$ROOT/fuzz"
  cargo fuzz run "$TARGET" "$CORPUS" --jobs "$JOBS" -- \
    -max_total_time="$SECONDS_TO_RUN" "${FLAGS[@]}" -artifact_prefix="$ARTIFACTS/"
else
  echo "cargo-fuzz not found: building with cargo and cargo-fuzz's flags"
  RUSTFLAGS="-Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4 \
-Cllvm-args=-sanitizer-coverage-inline-8bit-counters -Cllvm-args=-sanitizer-coverage-pc-table \
-Cllvm-args=-sanitizer-coverage-trace-compares --cfg fuzzing -Zsanitizer=address \
-Cdebug-assertions -Coverflow-checks -Cforce-frame-pointers" \
    cargo build --manifest-path fuzz/Cargo.toml --target "$HOST" --release --locked --bin "$TARGET"
  (cd "$WORK" && "$BIN" "$CORPUS" -jobs="$JOBS" -workers="$JOBS" \
    -max_total_time="$SECONDS_TO_RUN" "${FLAGS[@]}" -artifact_prefix="$ARTIFACTS/")
fi
echo "artifacts (crashes, timeouts, OOMs):"
ls -la "$ARTIFACTS"

# The kept corpus: what the run found, minimised (-merge=1 keeps the inputs that add
# coverage), small files only, named by content.
if [ "$KEEP_BYTES" -gt 0 ]; then
  MERGED="$WORK/merged"
  mkdir -p "$MERGED"
  "$BIN" -merge=1 -max_len="$MAX_LEN" "$MERGED" "$CORPUS" >"$WORK/merge.log" 2>&1 || true
  kept=0
  for f in "$MERGED"/*; do
    [ -f "$f" ] || continue
    if [ "$(stat -c %s "$f")" -le "$KEEP_BYTES" ]; then
      cp "$f" "$KEPT/$(sha1sum "$f" | cut -c1-16)"
      kept=$((kept + 1))
    fi
  done
  echo "kept $kept small inputs of $(ls "$MERGED" | wc -l) in fuzz/corpus/$TARGET ($(du -sh "$KEPT" | cut -f1))"
fi
