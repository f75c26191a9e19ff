#!/usr/bin/env bash
# Fuzzes the deep EXR reader (fuzz/fuzz_targets/read_deep.rs) for a bounded time, starting
# from every deep file of the data folder, the damaged ones included.
#
#   bash scripts/fuzz.sh [seconds]      (default 300)
#
# Environment: DEEPCUT_DATA (default ../shared/data), FUZZ_JOBS (parallel fuzzing jobs,
# default 1), FUZZ_WORK (corpus and artifacts, default a new temporary folder, kept).
# Only the stable toolchain is needed: cargo-fuzz's nightly-only flags (-Zsanitizer=address)
# are accepted with RUSTC_BOOTSTRAP=1.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT="$(pwd)"
SECONDS_TO_RUN="${1:-300}"
DATA="${DEEPCUT_DATA:-$ROOT/../shared/data}"
JOBS="${FUZZ_JOBS:-1}"
WORK="${FUZZ_WORK:-$(mktemp -d "${TMPDIR:-/tmp}/deepcut-fuzz.XXXXXX")}"
export RUSTC_BOOTSTRAP=1

if ! cargo fuzz --version >/dev/null 2>&1; then
  echo "installing cargo-fuzz"
  cargo install cargo-fuzz --locked
fi
cargo fuzz --version

# Seeds: every EXR with the deep flag (version word bit 0x800) or named *.deep.exr, and
# everything in Damaged/ (files built to crash readers).
CORPUS="$WORK/corpus"
ARTIFACTS="$WORK/artifacts"
mkdir -p "$CORPUS" "$ARTIFACTS"
seeds=0
if [ -d "$DATA" ]; then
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
else
  echo "no data folder at $DATA: starting from an empty corpus" >&2
fi
echo "corpus: $CORPUS ($seeds seeds); artifacts: $ARTIFACTS"

# -max_len: the seeds are up to a few MB; mutating whole files is slow, so let libFuzzer
# work on prefixes up to 1 MiB (headers, offset tables and the first chunks).
cd "$ROOT/fuzz"
cargo fuzz run read_deep "$CORPUS" --jobs "$JOBS" -- \
  -max_total_time="$SECONDS_TO_RUN" -rss_limit_mb=2048 -timeout=10 -max_len=1048576 \
  -artifact_prefix="$ARTIFACTS/" -print_final_stats=1
echo "artifacts (crashes, timeouts, OOMs):"
ls -la "$ARTIFACTS"
