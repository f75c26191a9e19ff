#!/usr/bin/env bash
# Proves that a change of the code changed no output: builds the deepcut command at BASE (a
# git revision, default HEAD) in a temporary worktree and from the working tree, runs every
# command of the list below with both on the same inputs (the shared data, plus a multipart, a
# tiled, a volumetric input and a shot made from it), and compares every output file byte for
# byte, and stdout and stderr with the seconds taken blanked out. Prints one line per command
# and a SHA-256 list of the outputs; exits 1 when anything differs.
#
#   bash scripts/same_outputs.sh [BASE]          (DEEPCUT_DATA: data folder, ../shared/data)
#
# Environment: KEEP=1 keeps the folder of outputs; SAME_OUTPUTS_LIST=FILE writes the SHA-256
# list there too.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT="$(pwd)"
BASE="${1:-HEAD}"
DATA="$(cd "${DEEPCUT_DATA:-../shared/data}" && pwd)"
LOW="$DATA/openexr-images/v2/LowResLeftView"
IDS="$DATA/openexr-test-images"
[ -f "$LOW/Balls.exr" ] || { echo "same_outputs: no shared data at $DATA" >&2; exit 2; }
command -v oiiotool >/dev/null || { echo "same_outputs: needs oiiotool (openimageio-tools)" >&2; exit 2; }

T="$(mktemp -d "${TMPDIR:-/tmp}/deepcut-same.XXXXXX")"
cleanup() {
  git -C "$ROOT" worktree remove --force "$T/base-src" >/dev/null 2>&1 || true
  [ "${KEEP:-0}" = 1 ] && echo "kept $T" || rm -rf "$T"
}
trap cleanup EXIT

# Both builds: every binary of the workspace (one package before the split, two after).
build() { # SRC TARGET
  (cd "$1" && CARGO_TARGET_DIR="$2" cargo build --release --locked --workspace --bins -q)
}
git -C "$ROOT" worktree add --detach -q "$T/base-src" "$BASE"
echo "building $BASE and the working tree"
build "$T/base-src" "${SAME_OUTPUTS_BASE_TARGET:-$T/base-target}"
build "$ROOT" "${CARGO_TARGET_DIR:-$ROOT/target}"
OLD="${SAME_OUTPUTS_BASE_TARGET:-$T/base-target}/release/deepcut"
NEW="${CARGO_TARGET_DIR:-$ROOT/target}/release/deepcut"

# Inputs made once (with the base command and oiiotool), read by both.
IN="$T/in"
mkdir -p "$IN"
oiiotool "$LOW/Balls.exr" --attrib oiio:subimagename left "$LOW/Leaves.exr" \
  --attrib oiio:subimagename right --siappend -o "$IN/stereo.exr"
oiiotool "$LOW/Trunks.exr" --attrib oiio:subimagename left "$LOW/Trunks.exr" \
  --attrib oiio:subimagename right --siappend -o "$IN/stereo2.exr"
"$OLD" tidy "$LOW/Leaves.exr" --tiles 64x32 -o "$IN/tiled.exr" -q
"$OLD" compress "$LOW/Balls.exr" --tolerance 0.02 -o "$IN/ramps.exr" -q
"$OLD" flatten "$LOW/Trunks.exr" -o "$IN/trunks_flat.exr" -q
"$OLD" flatten "$LOW/Leaves.exr" -o "$IN/leaves_flat.exr" --float -q
"$OLD" demo --out "$IN/demo" --size 64 >/dev/null
"$OLD" shadow "$LOW/Balls.exr" -o "$IN/shadow.exr" -q
for f in 1 2 3; do
  ln -s "$LOW/$(sed -n "${f}p" <<<$'Balls.exr\nLeaves.exr\nTrunks.exr')" "$IN/shot.000$f.exr"
  ln -s "$LOW/Trunks.exr" "$IN/hold.000$f.exr"
done

# One command a line: NAME, then the arguments; @IN is the inputs' folder, @OUT the command's
# output folder (both runs write to their own).
cat >"$T/commands" <<EOF
info_balls info $LOW/Balls.exr
info_ids info $IDS/objectid.deep.exr $IDS/11.deep.exr
info_stereo info @IN/stereo.exr @IN/tiled.exr @IN/ramps.exr @IN/trunks_flat.exr
info_counts info $LOW/Leaves.exr --counts @OUT/counts.exr
flatten flatten $LOW/Balls.exr -o @OUT/flat.exr
flatten_float flatten $LOW/Leaves.exr -o @OUT/flat.exr --float --empty-depth 1e30 --depth opaque
flatten_half flatten $IDS/42.deep.exr -o @OUT/flat.exr --half --depth weighted --block-rows 7
flatten_tiled flatten @IN/tiled.exr -o @OUT/flat.exr
flatten_stereo flatten @IN/stereo.exr -o @OUT/flat.exr
flatten_part flatten @IN/stereo.exr --part right -o @OUT/flat.exr
flatten_ramps_lin flatten @IN/ramps.exr -o @OUT/flat.exr --model linear
flatten_ramps_exp flatten @IN/ramps.exr -o @OUT/flat.exr --model exponential
merge merge $LOW/Balls.exr $LOW/Leaves.exr $LOW/Trunks.exr -o @OUT/deep.exr --flat @OUT/flat.exr
merge_ordered merge $LOW/Balls.exr $LOW/Leaves.exr -o @OUT/deep.exr --coincident ordered --compression rle
merge_midpoint merge $LOW/Balls.exr $LOW/Leaves.exr -o @OUT/deep.exr --coincident midpoint --model linear --compression none
merge_tiles merge @IN/tiled.exr $LOW/Trunks.exr -o @OUT/deep.exr --tiles 32x32 --flat @OUT/flat.exr --block-rows 50
merge_stereo merge @IN/stereo.exr @IN/stereo2.exr -o @OUT/deep.exr --flat @OUT/flat.exr
merge_mixed merge @IN/ramps.exr $LOW/Leaves.exr -o @OUT/deep.exr --flat @OUT/flat.exr
merge_lin merge @IN/ramps.exr $LOW/Leaves.exr -o @OUT/deep.exr --model linear
merge_exp merge @IN/ramps.exr $LOW/Leaves.exr -o @OUT/deep.exr --model exponential --sanitise
cutout cutout $LOW/Balls.exr --by $LOW/Leaves.exr --by $LOW/Trunks.exr -o @OUT/flat.exr --deep @OUT/deep.exr
cutout_ramps cutout @IN/ramps.exr --by $LOW/Trunks.exr -o @OUT/flat.exr --deep @OUT/deep.exr --model linear
tidy tidy $LOW/Leaves.exr -o @OUT/deep.exr
tidy_log tidy $LOW/Balls.exr -o @OUT/deep.exr --coincident log --threads 1
compress compress $LOW/Balls.exr --tolerance 0.001 -o @OUT/deep.exr
compress_ramps compress @IN/ramps.exr --tolerance 0.05 -o @OUT/deep.exr
reduce reduce $LOW/Leaves.exr --cull 1 --drop 0.01 --consolidate 0.5:0.1 -o @OUT/deep.exr
reduce_cull reduce $LOW/Balls.exr --cull 0.9 -o @OUT/deep.exr --model linear
select_id select $IDS/objectid.deep.exr --id 1-40 -o @OUT/flat.exr --deep @OUT/deep.exr
select_name select $IDS/objectid.deep.exr --name 'circle/*' -o @OUT/flat.exr --by $IDS/42.deep.exr
select_64 select $IDS/64.deep.exr --id 3 -o @OUT/flat.exr
slice slice $LOW/Balls.exr --near 0 --far 160 -o @OUT/deep.exr --flat @OUT/flat.exr
slice_ramps_lin slice @IN/ramps.exr --near 100 --far 200 -o @OUT/deep.exr --model linear
slice_ramps_exp slice @IN/ramps.exr --near 100 --far 200 -o @OUT/deep.exr --model exponential
recolour recolour $LOW/Trunks.exr --from @IN/trunks_flat.exr -o @OUT/deep.exr
recolour_match recolour $LOW/Balls.exr --from @IN/trunks_flat.exr --match-alpha -o @OUT/deep.exr
resize resize $LOW/Balls.exr --scale 0.5 -o @OUT/deep.exr
resize_lanczos resize $LOW/Trunks.exr --width 300 --height 200 --filter lanczos3 -o @OUT/deep.exr
resize_gauss resize @IN/ramps.exr --scale 0.25 --filter gaussian --tolerance 0.01 -o @OUT/deep.exr
crop crop $LOW/Balls.exr --window 100,100,600,400 -o @OUT/deep.exr
crop_geometry crop @IN/tiled.exr --window 2000x100-500+50 -o @OUT/deep.exr
shadow shadow $LOW/Balls.exr $LOW/Leaves.exr -o @OUT/deep.exr
shadow_small shadow $LOW/Balls.exr --tolerance 0.01 -o @OUT/deep.exr --model linear
lookup lookup @IN/shadow.exr 400 300 150
lookup_out lookup @IN/shadow.exr -- -5 300 150
shot_flatten flatten @IN/shot.#.exr -o @OUT/f.#.exr --frames 1-3 --frame-jobs 1
shot_cutout cutout @IN/shot.%04d.exr --by @IN/hold.#.exr -o @OUT/c.#.exr --deep @OUT/d.#.exr --frames 3-1
shot_missing merge @IN/shot.#.exr $LOW/Trunks.exr -o @OUT/m.#.exr --frames 2-5 --skip-missing --frame-jobs 1
demo demo --out @OUT/demo --size 48 --threads 2
deepen deepen @IN/trunks_flat.exr -o @OUT/deep.exr
deepen_volume deepen @IN/leaves_flat.exr -o @OUT/deep.exr --z 300 --thickness 300
transform_whole transform $LOW/Balls.exr -o @OUT/deep.exr --translate 37,-21
transform_sub transform $LOW/Balls.exr -o @OUT/deep.exr --translate 0.5,0.25 --filter gaussian
transform_depth transform @IN/ramps.exr -o @OUT/deep.exr --depth-scale 2 --depth-offset 10 --model linear
grade grade $LOW/Leaves.exr -o @OUT/deep.exr --near 350 --near-ramp 150 --saturation 0.2 --gain 0.35,0.45,0.8
grade_masked grade $LOW/Leaves.exr -o @OUT/deep.exr --gain 2 --mask @IN/leaves_flat.exr:A --mix 0.5
keymix keymix $LOW/Balls.exr $LOW/Leaves.exr --mask @IN/leaves_flat.exr:A -o @OUT/deep.exr
points points @IN/demo/merge.exr -o @OUT/scene.ply
usage_none merge $LOW/Balls.exr
usage_bad flatten $LOW/Balls.exr -o @OUT/flat.exr --depth sideways
fail_missing flatten @IN/none.exr -o @OUT/flat.exr
fail_damaged flatten $DATA/openexr-images/Damaged/$(ls "$DATA/openexr-images/Damaged" | head -1) -o @OUT/flat.exr
EOF

# Runs every command with one binary into $T/RUN/NAME (outputs, stdout, stderr, status).
run_all() { # BIN RUN
  while read -r name args; do
    local out="$T/$2/$name"
    mkdir -p "$out"
    args="${args//@IN/$IN}"
    args="${args//@OUT/$out}"
    # shellcheck disable=SC2086 # the list's words are the arguments
    (cd "$T" && eval "\"$1\" $args" >"$out/.stdout" 2>"$out/.stderr"; echo $? >"$out/.status") || true
    # Times differ between runs; nothing else may.
    sed -i -E 's/ +[0-9]+(\.[0-9]+)? (s|ms)\b/ T \2/g' "$out/.stdout" "$out/.stderr"
    sed -i "s|$T/$2/|RUN/|g" "$out/.stdout" "$out/.stderr"
  done <"$T/commands"
}
echo "running $(wc -l <"$T/commands") commands with each build"
run_all "$OLD" old
run_all "$NEW" new

differ=0
while read -r name _; do
  if diff -r "$T/old/$name" "$T/new/$name" >"$T/diff.txt" 2>&1; then
    n=$(find "$T/new/$name" -type f ! -name '.*' | wc -l)
    printf 'same    %-20s %2d files, status %s\n' "$name" "$n" "$(cat "$T/new/$name/.status")"
  else
    differ=1
    printf 'DIFFERS %-20s\n' "$name"
    sed 's/^/    /' "$T/diff.txt" | head -20
  fi
done <"$T/commands"
(cd "$T/new" && find . -type f ! -name '.status' -print0 | sort -z | xargs -0 sha256sum) >"$T/sha256.txt"
echo "outputs compared: $(grep -vc '/\.std' "$T/sha256.txt") files, $(cat "$T"/new/*/* 2>/dev/null | wc -c) bytes"
[ -n "${SAME_OUTPUTS_LIST:-}" ] && cp "$T/sha256.txt" "$SAME_OUTPUTS_LIST"
if [ "$differ" = 0 ]; then echo "same_outputs: every output of $BASE and the working tree is identical"; fi
exit "$differ"
