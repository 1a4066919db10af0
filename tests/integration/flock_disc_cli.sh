#!/usr/bin/env bash
# flock-disc end to end: collect windows from simulated flights, init, train,
# info and predict; the same collect with 1 and 2 threads gives identical
# files; bad files give clear errors with a non-zero exit.
# Usage: flock_disc_cli.sh FLOCK_DISC EXPERIMENT.json
set -euo pipefail
bin="$1"; exp="$2"
w="$(mktemp -d /tmp/privflock-disc.XXXXXX)"
trap 'rm -rf "$w"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$bin" collect --experiment "$exp" --flights 6 --hand-tuned --threads 2 --out-windows "$w/x.npy" --out-labels "$w/y.npy" \
  > "$w/collect.json" 2> "$w/collect.log" || fail "collect: $(tail -3 "$w/collect.log")"
"$bin" collect --experiment "$exp" --flights 6 --hand-tuned --threads 1 --out-windows "$w/x1.npy" --out-labels "$w/y1.npy" \
  > /dev/null 2>&1 || fail "collect (1 thread)"
cmp -s "$w/x.npy" "$w/x1.npy" && cmp -s "$w/y.npy" "$w/y1.npy" || fail "collect depends on the thread count"
windows=$(/usr/bin/python3 -c "import json,sys; print(json.load(open('$w/collect.json'))['windows'])")
[ "$windows" -gt 0 ] || fail "collect wrote no windows"

"$bin" train --windows "$w/x.npy" --labels "$w/y.npy" --epochs 3 --seed 4 --out "$w/a.bin" > "$w/train.log" 2>&1 \
  || fail "train: $(tail -3 "$w/train.log")"
"$bin" train --windows "$w/x.npy" --labels "$w/y.npy" --epochs 3 --seed 4 --out "$w/b.bin" > /dev/null 2>&1
cmp -s "$w/a.bin" "$w/b.bin" || fail "same seed, same data gave different weights"
grep -qi "accuracy" "$w/train.log" || fail "train printed no accuracy"

"$bin" info "$w/a.bin" > "$w/info.json"
grep -q "parameter" "$w/info.json" || fail "info: $(cat "$w/info.json")"
"$bin" predict "$w/a.bin" "$w/x.npy" > "$w/pred.json"
n=$(/usr/bin/python3 -c "import json; d=json.load(open('$w/pred.json')); d=d.get('logits', d); print(len(d))")
[ "$n" = "$windows" ] || fail "predict gave $n rows for $windows windows"

# The set network: trained reproducibly, its file says so, predict reads the
# architecture from the file; a --weights file of another architecture is a bad command line.
"$bin" train --architecture set --shuffle-robots --windows "$w/x.npy" --labels "$w/y.npy" --epochs 2 --seed 4 \
  --out "$w/s.bin" > "$w/train_set.log" 2>&1 || fail "train set: $(tail -3 "$w/train_set.log")"
"$bin" train --architecture set --shuffle-robots --windows "$w/x.npy" --labels "$w/y.npy" --epochs 2 --seed 4 \
  --out "$w/s2.bin" > /dev/null 2>&1
cmp -s "$w/s.bin" "$w/s2.bin" || fail "set network: same seed, same data gave different weights"
"$bin" info "$w/s.bin" | grep -q '"architecture": "set"' || fail "info does not name the set architecture"
"$bin" info "$w/a.bin" | grep -q '"architecture": "cnn"' || fail "info does not name the cnn architecture"
"$bin" predict "$w/s.bin" "$w/x.npy" > "$w/pred_set.json" || fail "predict with set weights"
"$bin" train --weights "$w/s.bin" --windows "$w/x.npy" --labels "$w/y.npy" --epochs 1 --out "$w/s3.bin" > /dev/null 2>&1 \
  || fail "continue training set weights"
set +e; "$bin" train --weights "$w/s.bin" --architecture cnn --windows "$w/x.npy" --labels "$w/y.npy" --epochs 1 \
  --out "$w/bad.bin" > "$w/err" 2>&1; rc=$?; set -e
[ "$rc" -eq 2 ] && grep -q "architecture" "$w/err" || fail "architecture mismatch: exit $rc, $(cat "$w/err")"
"$bin" init --robots 9 --samples 11 --architecture set --out "$w/i.bin" | grep -q '"parameters":16769' \
  || fail "init --architecture set"

# Damaged inputs: clear error, non-zero exit, no crash (exit codes >= 128 are signals).
head -c 100 "$w/a.bin" > "$w/trunc.bin"
set +e; "$bin" info "$w/trunc.bin" > "$w/err" 2>&1; rc=$?; set -e
[ "$rc" -ne 0 ] && [ "$rc" -lt 128 ] || fail "truncated weights: exit $rc"
grep -q "trunc.bin" "$w/err" || fail "error does not name the file: $(cat "$w/err")"
set +e; "$bin" predict "$w/a.bin" "$w/y.npy" > "$w/err" 2>&1; rc=$?; set -e
[ "$rc" -ne 0 ] && [ "$rc" -lt 128 ] || fail "labels given as windows: exit $rc"
echo "1 passed, 0 failed"
