#!/usr/bin/env bash
# The streaming run: two generated 4096x2160 inputs of 32 point samples per pixel each
# (283 million samples per file) merged to deep and flat outputs block by block, with the
# peak resident memory and the time of the command; beside it the whole image at once
# (--block-rows 0) at the largest size that fits in memory, and the streamed run at that
# size. Files go to a temporary folder (several GB; removed at the end unless KEEP=1).
#
#   bash scripts/stream4k.sh [samples-streamed] [samples-in-memory]    (default 32 8)
#
# Environment: STREAM_DIR (where the files go, default a new folder under $TMPDIR or /tmp),
# WIDTH, HEIGHT (default 4096 2160), KEEP=1 keeps the files.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
BIG="${1:-32}"
SMALL="${2:-8}"
WIDTH="${WIDTH:-4096}"
HEIGHT="${HEIGHT:-2160}"
DIR="${STREAM_DIR:-$(mktemp -d "${TMPDIR:-/tmp}/deepcut-stream.XXXXXX")}"
mkdir -p "$DIR"
[ -x /usr/bin/time ] || { echo "needs GNU time (apt-get install time)" >&2; exit 1; }
cargo build --release --locked --bin deepcut --example big_scene
TARGET="${CARGO_TARGET_DIR:-target}"
DEEPCUT="$TARGET/release/deepcut"
SCENE="$TARGET/release/examples/big_scene"
cleanup() { [ "${KEEP:-0}" = 1 ] || rm -rf "$DIR"; }
trap cleanup EXIT

# One merge under GNU time: prints samples per pixel, mode, seconds, peak RSS in MiB.
measure() {
  local spp="$1" mode="$2"; shift 2
  local log="$DIR/time.log"
  /usr/bin/time -f "%e %M" -o "$log" "$DEEPCUT" merge "$DIR/a.exr" "$DIR/b.exr" \
    -o "$DIR/m.exr" --flat "$DIR/f.exr" -q "$@"
  read -r secs kib < "$log"
  printf '| %s | %s | %s | %.1f | %.0f | %.2f | %.2f |\n' "$spp" "$mode" \
    "$(( WIDTH * HEIGHT * spp * 2 ))" "$secs" "$((kib / 1024))" \
    "$(du -m "$DIR/a.exr" | cut -f1 | awk '{print $1/1024}')" \
    "$(du -m "$DIR/m.exr" | cut -f1 | awk '{print $1/1024}')"
}

echo "deepcut $("$DEEPCUT" --version | cut -d' ' -f2), $(nproc) cores, $(free -g | awk '/Mem:/{print $2}') GiB"
echo
echo "| samples per pixel per input | mode | input samples | seconds | peak RSS (MiB) | one input (GiB) | deep output (GiB) |"
echo "|---|---|---|---|---|---|---|"
"$SCENE" "$DIR/a.exr" "$DIR/b.exr" "$WIDTH" "$HEIGHT" "$SMALL" > "$DIR/gen.log"
measure "$SMALL" "whole image (--block-rows 0)" --block-rows 0
cp "$DIR/m.exr" "$DIR/m-whole.exr"; cp "$DIR/f.exr" "$DIR/f-whole.exr"
measure "$SMALL" "streamed (default blocks)"
cmp "$DIR/m.exr" "$DIR/m-whole.exr" && cmp "$DIR/f.exr" "$DIR/f-whole.exr"
rm -f "$DIR/m-whole.exr" "$DIR/f-whole.exr"
"$SCENE" "$DIR/a.exr" "$DIR/b.exr" "$WIDTH" "$HEIGHT" "$BIG" > "$DIR/gen.log"
cat "$DIR/gen.log" >&2
measure "$BIG" "streamed (default blocks)"
echo
echo "the streamed and whole-image outputs at $SMALL samples per pixel are the same bytes"
