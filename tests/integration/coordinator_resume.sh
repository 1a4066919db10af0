#!/usr/bin/env bash
# flock-coordinator as a process: SIGKILL (or SIGINT) mid-run then --resume gives outputs
# byte-identical to an uninterrupted run; a finished run refuses a fresh start
# in its directory; --resume with another experiment file is refused.
# Usage: coordinator_resume.sh FLOCK_COORDINATOR EXPERIMENT.json
set -euo pipefail
bin="$1"; exp="$2"
work="$(mktemp -d /tmp/privflock-resume.XXXXXX)"
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$bin" "$exp" --out "$work/whole" --local-threads 2 > "$work/whole.out" 2>&1 || fail "uninterrupted run failed: $(tail -5 "$work/whole.out")"

# Kill with SIGKILL once generations.jsonl has 3 lines (mid-run), twice in a row.
"$bin" "$exp" --out "$work/killed" --local-threads 2 > /dev/null 2>&1 &
pid=$!
for _ in $(seq 1 3000); do
  [ -f "$work/killed/generations.jsonl" ] && [ "$(wc -l < "$work/killed/generations.jsonl")" -ge 3 ] && break
  sleep 0.01
done
kill -9 "$pid" 2>/dev/null || fail "run finished before it could be killed"
wait "$pid" 2>/dev/null || true
echo "killed after $(wc -l < "$work/killed/generations.jsonl") generation lines"

"$bin" "$exp" --resume "$work/killed" --local-threads 1 > /dev/null 2>&1 &
pid=$!
for _ in $(seq 1 3000); do
  [ "$(wc -l < "$work/killed/generations.jsonl")" -ge 6 ] && break
  sleep 0.01
done
kill -9 "$pid" 2>/dev/null || echo "(second run finished before the second kill)"
wait "$pid" 2>/dev/null || true

"$bin" "$exp" --resume "$work/killed" --local-threads 2 > "$work/resume.out" 2>&1 || fail "resume failed: $(tail -5 "$work/resume.out")"

for f in generations.jsonl discriminator.bin pretrain.json summary.json champions/min_F.csv champions/min_Y.csv; do
  cmp -s "$work/whole/$f" "$work/killed/$f" || fail "$f differs after kill and resume"
done
[ "$(wc -l < "$work/whole/flights.jsonl")" = "$(wc -l < "$work/killed/flights.jsonl")" ] || fail "flights.jsonl line counts differ"

# SIGINT (Ctrl-C) stops with exit 130 after the last checkpoint; --resume then finishes identically.
"$bin" "$exp" --out "$work/interrupted" --local-threads 1 > "$work/int.out" 2>&1 &
pid=$!
for _ in $(seq 1 3000); do
  [ -f "$work/interrupted/generations.jsonl" ] && [ "$(wc -l < "$work/interrupted/generations.jsonl")" -ge 2 ] && break
  sleep 0.01
done
kill -INT "$pid" 2>/dev/null || fail "run finished before SIGINT"
set +e; wait "$pid"; rc=$?; set -e
[ "$rc" = 130 ] || fail "SIGINT: exit $rc, expected 130: $(tail -3 "$work/int.out")"
grep -q -- "--resume" "$work/int.out" || fail "SIGINT: no resume hint"
"$bin" "$exp" --resume "$work/interrupted" --local-threads 2 > /dev/null 2>&1 || fail "resume after SIGINT"
for f in generations.jsonl discriminator.bin summary.json; do
  cmp -s "$work/whole/$f" "$work/interrupted/$f" || fail "$f differs after SIGINT and resume"
done

# A fresh start in a directory that holds a run is refused (exit 2), nothing touched.
before="$(md5sum "$work/whole/generations.jsonl")"
set +e; "$bin" "$exp" --out "$work/whole" > "$work/again.out" 2>&1; rc=$?; set -e
[ "$rc" = 2 ] || fail "fresh start over an existing run exited $rc"
grep -q -- "--resume" "$work/again.out" || fail "refusal does not suggest --resume"
[ "$before" = "$(md5sum "$work/whole/generations.jsonl")" ] || fail "refused run touched generations.jsonl"

# Resuming with another experiment file is refused with a message naming both.
sed 's/"seed": 5/"seed": 6/' "$exp" > "$work/other.json"
set +e; "$bin" "$work/other.json" --resume "$work/killed" > "$work/other.out" 2>&1; rc=$?; set -e
[ "$rc" = 1 ] || fail "resume with another experiment exited $rc"
grep -q "checkpoint was written by experiment" "$work/other.out" || fail "no clear refusal: $(cat "$work/other.out")"

echo "1 passed, 0 failed"
