#!/usr/bin/env bash
# Bad input never corrupts or destroys: a log cut or deleted behind a
# checkpoint's back is refused and left alone; a refused --resume leaves the
# directory exactly as it was; --resume of no run and --out onto someone's
# files are refused; experiment names cannot escape runs/; outputs never
# replace devices, FIFOs or symlinks; a spawned worker that cannot start ends
# the run with a clear error; command-line errors exit 2 in every program.
# Usage: hostile_input.sh BUILD_DIR EXPERIMENT.json
set -euo pipefail
build="$(cd "$1" && pwd)"; exp="$(cd "$(dirname "$2")" && pwd)/$(basename "$2")"
coord="$build/coordinator/flock-coordinator"
disc="$build/tools/flock-disc"
sim="$build/tools/flock-sim"
w="$(mktemp -d /tmp/privflock-hostile.XXXXXX)"
trap 'rm -rf "$w"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
tree_digest() { (cd "$1" && find . -type f -print0 | sort -z | xargs -0 md5sum; find . | sort) | md5sum; }
run_rc() { set +e; "$@" > "$w/out" 2>&1; rc=$?; set -e; }
expect() {  # expect RC TEXT COMMAND...
  local want="$1" text="$2"; shift 2
  run_rc "$@"
  [ "$rc" = "$want" ] || fail "exit $rc (want $want) for $*: $(tail -3 "$w/out")"
  grep -qF -- "$text" "$w/out" || fail "message lacks '$text' for $*: $(tail -3 "$w/out")"
}

# A run stopped after a few generations (SIGTERM), to resume in many ways.
"$coord" "$exp" --out "$w/base" --local-threads 2 > "$w/base.out" 2>&1 &
pid=$!
for _ in $(seq 1 3000); do
  [ -f "$w/base/generations.jsonl" ] && [ "$(wc -l < "$w/base/generations.jsonl")" -ge 3 ] && break
  sleep 0.01
done
kill -TERM "$pid" 2>/dev/null || fail "run finished before SIGTERM"
set +e; wait "$pid"; rc=$?; set -e
[ "$rc" = 130 ] || fail "SIGTERM: exit $rc"

# 1. A log shorter than the checkpoint says (cut mid-line, or deleted) is refused; nothing changes.
for damage in "truncate -s -20 generations.jsonl" "rm flights.jsonl" "sed -i 1s/task_id/tusk_id/ flights.jsonl"; do
  rm -rf "$w/r"; cp -a "$w/base" "$w/r"
  (cd "$w/r" && eval "$damage")
  before="$(tree_digest "$w/r")"
  expect 1 "restore it, or start a new run" "$coord" "$exp" --resume "$w/r" --local-threads 2
  [ "$before" = "$(tree_digest "$w/r")" ] || fail "refused resume ($damage) changed the directory"
done

# 2. A refused --resume (another experiment; a checkpoint copied from another run) changes nothing.
sed 's/"seed": 5/"seed": 6/' "$exp" > "$w/other.json"
rm -rf "$w/r"; cp -a "$w/base" "$w/r"
before="$(tree_digest "$w/r")"
expect 1 "checkpoint was written by experiment" "$coord" "$w/other.json" --resume "$w/r"
[ "$before" = "$(tree_digest "$w/r")" ] || fail "a refused resume (other experiment) changed the directory"
"$coord" "$w/other.json" --out "$w/other-run" --local-threads 2 > /dev/null 2>&1 || fail "other run failed"
cp "$w/other-run/checkpoint/state.ckpt" "$w/r/checkpoint/state.ckpt"
before="$(tree_digest "$w/r")"
expect 1 "checkpoint was written by experiment" "$coord" "$exp" --resume "$w/r"
[ "$before" = "$(tree_digest "$w/r")" ] || fail "a refused resume (foreign checkpoint) changed the directory"

# 3. The untouched copy still resumes to the end.
"$coord" "$exp" --resume "$w/base" --local-threads 2 > "$w/resume.out" 2>&1 || fail "resume: $(tail -3 "$w/resume.out")"

# 4. --resume of an empty or unrelated directory, --out onto someone's files: refused, untouched.
mkdir -p "$w/empty" "$w/mine"; echo "my notes" > "$w/mine/notes.txt"
expect 2 "holds no privflock run" "$coord" "$exp" --resume "$w/empty"
[ -z "$(ls -A "$w/empty")" ] || fail "--resume of an empty directory wrote into it"
expect 2 "holds no privflock run" "$coord" "$exp" --resume "$w/mine"
expect 2 "is not empty" "$coord" "$exp" --out "$w/mine"
[ "$(ls -A "$w/mine")" = "notes.txt" ] || fail "--out onto a non-empty directory wrote into it"
expect 2 "already holds a run" "$coord" "$exp" --out "$w/base"

# 5. A run stopped before its first checkpoint (in pretraining) says so, and --resume starts it again.
sed 's/"flights": 12/"flights": 400/' "$exp" > "$w/long-pretrain.json"
"$coord" "$w/long-pretrain.json" --out "$w/early" --local-threads 1 > "$w/early.out" 2>&1 &
pid=$!
for _ in $(seq 1 3000); do
  [ -s "$w/early/experiment.json" ] && break
  sleep 0.01
done
sleep 1  # well inside 400 pretraining flights on one thread
kill -TERM "$pid" 2>/dev/null || true
set +e; wait "$pid"; rc=$?; set -e
if [ "$rc" = 130 ] && [ ! -e "$w/early/checkpoint/state.ckpt" ]; then
  grep -q "before the first checkpoint" "$w/early.out" || fail "early stop: $(tail -3 "$w/early.out")"
  ! grep -q "The last checkpoint is in" "$w/early.out" || fail "early stop names a checkpoint that does not exist"
  "$coord" "$w/long-pretrain.json" --resume "$w/early" --local-threads 2 > /dev/null 2>&1 || fail "resume of an early-stopped run"
  [ "$(wc -l < "$w/early/generations.jsonl")" = 9 ] || fail "the early-stopped run did not run to its end"
  [ "$(grep -c '"phase":"pretrain"' "$w/early/flights.jsonl")" = 400 ] || fail "pretraining flights were logged twice or lost"
else
  echo "(the early stop came after the first checkpoint; case skipped)"
fi

# 6. Experiment names cannot escape runs/ or put control bytes in paths.
mkdir -p "$w/cwd"
for name in '../../escape' "$(printf 'a%.0s' $(seq 1 5000))" 'new\nline\u001b[31m'; do
  printf '{"name": "%s", "flight": {"flocking_s": 12, "settle_s": 2}, "ga": {"population": 4, "generations": 0},
          "pretrain": {"flights": 0}}' "$name" > "$w/cwd/named.json"
  (cd "$w/cwd" && "$coord" named.json --local-threads 1 > "$w/named.out" 2>&1) \
    || fail "run named '${name:0:20}...' failed: $(tail -3 "$w/named.out")"
done
[ ! -e "$w/escape" ] && [ ! -e "$w/cwd/../escape" ] || fail "a name escaped runs/"
bad=$(cd "$w/cwd/runs" && ls | LC_ALL=C grep -c '[^A-Za-z0-9._+-]' || true)
[ "$bad" = 0 ] || fail "run directory names hold unsafe characters: $(ls "$w/cwd/runs")"
[ "$(ls "$w/cwd/runs" | wc -l)" = 3 ] || fail "expected 3 run directories: $(ls "$w/cwd/runs")"

# 7. Outputs never replace a device, FIFO or symlink.
mkfifo "$w/fifo"; ln -s "$w/target" "$w/link"; echo keep > "$w/target"
for out in "$w/fifo" "$w/link" /dev/null; do
  expect 1 "refusing to write" "$disc" init --robots 9 --samples 11 --seed 1 --out "$out"
  run_rc "$sim" --experiment "$exp" --csv "$out"
  [ "$rc" = 2 ] || fail "flock-sim --csv $out exited $rc"
done
[ -p "$w/fifo" ] && [ -L "$w/link" ] && [ "$(cat "$w/target")" = keep ] || fail "an output replaced a special file"

# 8. A spawned worker that cannot start ends the run with a clear error (exit 1), not a wait forever.
start=$(date +%s)
expect 1 "every spawned worker exited" timeout 60 "$coord" "$exp" --out "$w/spawnfail" --spawn-workers 2 \
  --worker-exe /bin/false
grep -q "exited with status 1" "$w/out" || fail "the worker's exit status is not logged"
[ $(( $(date +%s) - start )) -lt 30 ] || fail "took $(( $(date +%s) - start )) s to notice"

# 9. Command-line errors exit 2 (not CLI11's 105-109) in every program; --help exits 0.
for b in coordinator/flock-coordinator worker/flock-worker tools/flock-monitor tools/flock-disc tools/flock-sim; do
  run_rc "$build/$b" --no-such-flag
  [ "$rc" = 2 ] || fail "$b --no-such-flag exited $rc"
  run_rc "$build/$b" --help
  [ "$rc" = 0 ] || fail "$b --help exited $rc"
done
run_rc "$disc" train --epochs 0x3
[ "$rc" = 2 ] || fail "flock-disc train --epochs 0x3 exited $rc"
for seed in -1 18446744073709551616 3x; do
  expect 2 "--seed must be an integer" "$sim" --experiment "$exp" --seed "$seed"
done
"$sim" --experiment "$exp" --seed 18446744073709551615 > "$w/sim.json" || fail "the largest seed was refused"
grep -q '"seed": 18446744073709551615' "$w/sim.json" || fail "the largest seed was not kept"

echo "1 passed, 0 failed"
