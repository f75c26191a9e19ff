#!/usr/bin/env bash
# Times of the deep operations as whole processes of the deepcut command on the LowRes scene
# (Balls, Leaves: 1024 x 576) and the demo scene (512 x 512, which records its camera): per
# operation the best wall time of 3 runs and the command's own summary line (samples in and
# out). The identities' errors are the tests' [figures] lines (docs/operations.md).
#
#   bash scripts/ops_figures.sh      (DEEPCUT_DATA: the data folder, default ../shared/data)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
DATA="${DEEPCUT_DATA:-../shared/data}"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-build/cargo}"
cargo build --release --locked -p deepcut-cli >&2
DC="$CARGO_TARGET_DIR/release/deepcut"
T="$(mktemp -d)"
trap 'rm -rf "$T"' EXIT
L="$DATA/openexr-images/v2/LowResLeftView"
"$DC" flatten "$L/Balls.exr" -o "$T/balls-flat.exr" --float -q
"$DC" flatten "$L/Leaves.exr" -o "$T/leaves-flat.exr" --float -q
"$DC" demo --out "$T/demo" --size 512 >/dev/null
# A mask over the whole frame: Leaves' flattened alpha (0 to 1).
MASK="$T/leaves-flat.exr:A"

best() {  # best wall time of 3 runs of "$@", in ms; the last run's summary line kept
  local b="" s e ms
  for _ in 1 2 3; do
    s=$(date +%s%N)
    "$@" >"$T/summary" 2>&1
    e=$(date +%s%N)
    ms=$(((e - s) / 1000000))
    if [ -z "$b" ] || [ "$ms" -lt "$b" ]; then b=$ms; fi
  done
  echo "$b"
}

row() {  # name, then the command's arguments
  local name="$1"
  shift
  local ms
  ms=$(best "$DC" "$@")
  local short="s|$T/||g; s|$L/||g"
  printf '| %s | `deepcut %s` | %s ms | %s |\n' "$name" "$(echo "$*" | sed "$short")" "$ms" \
    "$(head -n1 "$T/summary" | sed "$short")"
}

echo "| operation | command | best of 3 | the command's summary |"
echo "|---|---|---|---|"
row "deepen, points" deepen "$T/balls-flat.exr" -o "$T/d.exr"
row "deepen, volumes" deepen "$T/balls-flat.exr" -o "$T/v.exr" --thickness 2 --model linear
row "translate, whole pixels" transform "$L/Balls.exr" -o "$T/t.exr" --translate 37,-21
row "translate, sub-pixel" transform "$L/Balls.exr" -o "$T/s.exr" --translate 0.5,0.25
row "depth z·2+10" transform "$L/Balls.exr" -o "$T/z.exr" --depth-scale 2 --depth-offset 10
row "grade, range and ramps" grade "$L/Leaves.exr" -o "$T/g.exr" --gain 0.5,0.6,1 --saturation 0.3 --near 300 --near-ramp 100 --far 800 --far-ramp 100
row "grade, masked" grade "$L/Leaves.exr" -o "$T/gm.exr" --gain 2 --mask "$MASK"
row "keymix" keymix "$L/Balls.exr" "$L/Leaves.exr" --mask "$MASK" -o "$T/k.exr"
row "points (demo, 512²)" points "$T/demo/merge.exr" -o "$T/p.ply"
