#!/usr/bin/env bash
# The faults a render farm brings, at length (the quick versions are cli/tests/farm_faults.rs
# and cli_crash_safety.rs, in the test command):
#
#   1. kills:  a shot of FRAMES frames (default 120) merged in tasks of CHUNK frames (default
#              10), each task killed with SIGKILL at a random moment and retried with
#              --skip-existing until it runs to its end; then every output is compared byte
#              for byte with a clean run's, no temporary file (.NAME.deepcut-tmp.*) may be
#              left, and a requeue of the whole shot must skip every frame; ROUNDS times
#              (default 10), from nothing each time.
#   2. disk:   the shot written to a tmpfs too small for it (mounted here when run as root,
#              else skipped): every frame that does not fit fails with one clear line, no
#              output is partial, the outputs that were there are untouched.
#   3. memory: one job under `ulimit -v` caps from 100 MiB to 1 GiB, whole image and in
#              blocks: each run either succeeds with the bytes of an uncapped run or fails
#              with an OutOfMemory error; never an abort, a panic or a signal. The peak
#              resident memory of the whole image and of the blocks (GNU time, if installed).
#
#   bash scripts/farm_soak.sh [work-dir]     (default: a fresh temporary folder, removed after)
#
# Environment: FRAMES, CHUNK, ROUNDS, SEED (for $RANDOM, printed), DEEPCUT_CLI (default: the release
# build of this checkout, built here), CARGO_TARGET_DIR.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
FRAMES="${FRAMES:-120}"
CHUNK="${CHUNK:-10}"
ROUNDS="${ROUNDS:-10}"
SEED="${SEED:-$$}"
RANDOM=$SEED
START=$SECONDS
step() { printf '\n===== %s [%ss] =====\n' "$*" "$((SECONDS - START))"; }

if [ -z "${DEEPCUT_CLI:-}" ]; then
  step "cargo build --release -p deepcut-cli"
  cargo build --release --locked -p deepcut-cli
  DEEPCUT_CLI="${CARGO_TARGET_DIR:-target}/release/deepcut"
fi
D="$(cd "$(dirname "$DEEPCUT_CLI")" && pwd)/$(basename "$DEEPCUT_CLI")"
if [ -n "${1:-}" ]; then
  W="$1"; mkdir -p "$W"; W="$(cd "$W" && pwd)"
else
  W="$(mktemp -d)"; trap 'rm -rf "$W"' EXIT
fi
echo "seed $SEED, work in $W, deepcut at $D"

step "A shot of $FRAMES frames: crops of the demo scene's passes"
"$D" demo --out "$W/demo" --size 128 >/dev/null
mkdir -p "$W/shot"
for ((f = 1; f <= FRAMES; f++)); do
  win="64x48+$((f % 60))+$((f % 70 % 40))"
  "$D" crop "$W/demo/surfaces.exr" -o "$W/shot/beauty.$(printf %04d "$f").exr" --window "$win" >/dev/null
  "$D" crop "$W/demo/particles.exr" -o "$W/shot/fx.$(printf %04d "$f").exr" --window "$win" >/dev/null
done
merge() { # merge OUT-DIR RANGE [options]
  local out="$1" range="$2"; shift 2
  "$D" merge "$W/shot/beauty.#.exr" "$W/shot/fx.#.exr" -o "$out/comp.#.exr" \
    --flat "$out/flat.#.exr" --frames "$range" --quiet "$@"
}

step "1. kills: a clean run, then tasks of $CHUNK frames killed and retried"
mkdir -p "$W/clean" "$W/farm"
t0=$(date +%s.%N)
merge "$W/clean" "1-$FRAMES"
clean=$(awk "BEGIN { printf \"%.2f\", $(date +%s.%N) - $t0 }")
# A task's time, in microseconds; kills fall anywhere in 0 to 1.5 times it.
task_us=$(awk "BEGIN { printf \"%d\", $clean * 1000000 * $CHUNK / $FRAMES }")
kills=0; runs=0; compared=0; bytes=0; t0=$SECONDS
for ((round = 1; round <= ROUNDS; round++)); do
rm -rf "$W/farm"; mkdir -p "$W/farm"
for ((first = 1; first <= FRAMES; first += CHUNK)); do
  last=$((first + CHUNK - 1)); ((last > FRAMES)) && last=$FRAMES
  while :; do
    runs=$((runs + 1))
    merge "$W/farm" "$first-$last" --skip-existing &
    pid=$!
    wait_us=$(((RANDOM * 32768 + RANDOM) % (task_us * 3 / 2 + 1)))
    sleep "$(awk "BEGIN { print $wait_us / 1000000 }")"
    kill -KILL "$pid" 2>/dev/null || true
    rc=0; wait "$pid" 2>/dev/null || rc=$?
    [ "$rc" -eq 0 ] && break # it ended before the signal
    if [ "$rc" -eq 137 ]; then kills=$((kills + 1)); continue; fi
    echo "task $first-$last failed with exit $rc" >&2; exit 1
  done
done
n=0
for f in "$W/clean"/*.exr; do
  name="$(basename "$f")"
  cmp -s "$f" "$W/farm/$name" || { echo "round $round: farm/$name differs from the clean run's" >&2; exit 1; }
  n=$((n + 1)); bytes=$((bytes + $(stat -c %s "$f")))
done
compared=$((compared + n))
[ "$n" -eq $((2 * FRAMES)) ] || { echo "$n outputs, expected $((2 * FRAMES))" >&2; exit 1; }
[ "$(ls -A "$W/farm" | wc -l)" -eq "$n" ] || { echo "extra files in farm/:" >&2; ls -A "$W/farm" | grep -v '^comp\.\|^flat\.' >&2; exit 1; }
left=$(find "$W" -name '.*.deepcut-tmp.*' | wc -l)
[ "$left" -eq 0 ] || { echo "round $round: $left temporary files left" >&2; exit 1; }
out=$("$D" merge "$W/shot/beauty.#.exr" "$W/shot/fx.#.exr" -o "$W/farm/comp.#.exr" \
  --flat "$W/farm/flat.#.exr" --frames "1-$FRAMES" --skip-existing | tail -1)
case "$out" in *"$FRAMES skipped"*) ;; *) echo "the requeue ran frames: $out" >&2; exit 1 ;; esac
done
farm_time=$((SECONDS - t0))
echo "[figures] farm soak: $ROUNDS rounds of $FRAMES frames in tasks of $CHUNK, $kills kills survived" \
  "in $runs runs, $compared outputs ($bytes bytes) equal to a clean run's, no temporary file left," \
  "a requeue skipping every frame, in ${farm_time} s (a clean run: ${clean} s)"

step "2. disk: the shot on a tmpfs too small for it"
if [ "$(id -u)" -eq 0 ] && mkdir -p "$W/small" && mount -t tmpfs -o size=1m tmpfs "$W/small" 2>/dev/null; then
  printf 'an old output' >"$W/small/comp.0001.exr"
  rc=0; merge "$W/small" "1-$FRAMES" 2>"$W/disk.err" || rc=$?
  failed=$(grep -c '^deepcut: frame' "$W/disk.err" || true)
  written=0; partial=0
  for f in "$W/small"/comp.*.exr "$W/small"/flat.*.exr; do
    [ -e "$f" ] || continue
    n="$(basename "$f")"
    [ "$n" = comp.0001.exr ] && continue
    if cmp -s "$f" "$W/clean/$n"; then written=$((written + 1)); else partial=$((partial + 1)); fi
  done
  # Frame 1's old output is kept, or replaced whole by frame 1 (if it fitted).
  if cmp -s "$W/small/comp.0001.exr" "$W/clean/comp.0001.exr"; then old="an old output"; written=$((written + 1))
  else old=$(cat "$W/small/comp.0001.exr" 2>/dev/null || true); fi
  left=$(find "$W/small" -name '.*.deepcut-tmp.*' | wc -l)
  umount "$W/small"
  grep -m1 'No space left' "$W/disk.err" >/dev/null || { echo "no clear message:" >&2; head -3 "$W/disk.err" >&2; exit 1; }
  [ "$partial" -eq 0 ] && [ "$left" -eq 0 ] && [ "$old" = "an old output" ] ||
    { echo "partial $partial, temporaries $left, old output '$old'" >&2; exit 1; }
  [ "$rc" -eq $((10 + failed > 125 ? 125 : 10 + failed)) ] || { echo "exit $rc for $failed failed frames" >&2; exit 1; }
  echo "[figures] full disk (1 MiB tmpfs): $written outputs whole, $failed frames failed with" \
    "'$(grep -m1 -o 'No space left on device' "$W/disk.err")', 0 partial, no temporary file, exit $rc"
else
  echo "skipped: mounting a tmpfs needs root"
fi

step "3. memory: one job under ulimit -v caps, whole image and in blocks"
"$D" demo --out "$W/big" --size 1024 >/dev/null
job=("$W/big/surfaces.exr" "$W/big/particles.exr" "$W/big/fog.exr")
"$D" merge "${job[@]}" -o "$W/uncapped.exr" --threads 2 >/dev/null
ok=0; oom=0; bad=0
for cap in $(seq 100 25 1000); do
  for rows in 0 16 default; do
    opt=(--block-rows "$rows"); [ "$rows" = default ] && opt=()
    rc=0
    (ulimit -v $((cap * 1024)) && exec "$D" merge "${job[@]}" -o "$W/capped.exr" "${opt[@]}" --threads 2) \
      >/dev/null 2>"$W/mem.err" || rc=$?
    if [ "$rc" -eq 0 ] && cmp -s "$W/capped.exr" "$W/uncapped.exr"; then ok=$((ok + 1))
    elif [ "$rc" -eq 1 ] && grep -q 'needs about\|cannot allocate\|exceeds the memory limit' "$W/mem.err"; then oom=$((oom + 1))
    else bad=$((bad + 1)); echo "cap $cap MiB, --block-rows $rows: exit $rc: $(head -c 300 "$W/mem.err")" >&2
    fi
    rm -f "$W/capped.exr"
  done
done
peak=""
if [ -x /usr/bin/time ]; then
  rss() { /usr/bin/time -f %M "$D" merge "${job[@]}" -o "$W/rss.exr" --threads 2 "$@" 2>&1 >/dev/null | tail -1; }
  peak="; peak resident: whole image $(( $(rss --block-rows 0) / 1024 )) MiB, 16 rows a block $(( $(rss --block-rows 16) / 1024 )) MiB"
fi
echo "[figures] memory caps 100 MiB to 1 GiB by 25 (x whole image, 16 rows, default blocks):" \
  "$ok runs done with the uncapped bytes, $oom OutOfMemory errors, $bad aborts, panics or signals$peak"
[ "$bad" -eq 0 ] || exit 1

step "Clean in $((SECONDS - START)) s"
