#!/usr/bin/env bash
# flock-coordinator over DDS with real flock-worker processes: the outputs are
# byte-identical to the in-process run with 1, 2 or 3 workers, with
# --spawn-workers, with a worker SIGKILLed mid-run, and with the coordinator
# SIGKILLed mid-run and resumed while the same workers stay up.
# Run inside a private network namespace (make test does).
# Usage: coordinator_dds.sh FLOCK_COORDINATOR FLOCK_WORKER EXPERIMENT.json DOMAIN LOOPBACK.xml
set -euo pipefail
coord="$1"; worker="$2"; exp="$3"; domain="$4"; profile="$5"
w="$(mktemp -d /tmp/privflock-dds.XXXXXX)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$w"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; for f in "$w"/*.log; do echo "== $f"; tail -n 5 "$f"; done >&2; exit 1; }
same() {  # same DIR: outputs equal the in-process run's
  for f in generations.jsonl discriminator.bin pretrain.json summary.json champions/min_F.csv; do
    cmp -s "$w/local/$f" "$1/$f" || fail "$f of $1 differs from the in-process run"
  done
}
start_worker() {  # start_worker NAME
  "$worker" --slots 1 --domain "$domain" --name "$1" --lease 2 > "$w/$1.log" 2>&1 &
  pids+=($!)
  last_pid=$!
}
stop_workers() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  pids=()
}
lines() { if [ -f "$1" ]; then wc -l < "$1"; else echo 0; fi; }

"$coord" "$exp" --out "$w/local" --local-threads 2 > "$w/local.log" 2>&1 || fail "in-process run"

for n in 1 2 3; do
  for i in $(seq 1 "$n"); do start_worker "w$n-$i"; done
  "$coord" "$exp" --out "$w/pool$n" --workers --domain "$domain" > "$w/pool$n.log" 2>&1 || fail "run on $n workers"
  same "$w/pool$n"
  stop_workers
  echo "ok: $n worker(s)"
done

"$coord" "$exp" --out "$w/spawned" --spawn-workers 2 --domain "$domain" > "$w/spawned.log" 2>&1 || fail "--spawn-workers"
same "$w/spawned"
[ -z "$(ls "$w/spawned/workers")" ] && fail "no worker logs"
echo "ok: --spawn-workers 2"

# The shipped loopback-only profile works for the coordinator and its workers.
"$coord" "$exp" --out "$w/profile" --spawn-workers 2 --domain "$domain" --profile "$profile" > "$w/profile.log" 2>&1 \
  || fail "--profile $profile"
same "$w/profile"
echo "ok: --profile deploy/fastdds/loopback.xml"

# A worker SIGKILLed mid-run: the run completes, identically.
start_worker victim; victim=$last_pid
start_worker survivor; survivor=$last_pid
"$coord" "$exp" --out "$w/victim" --workers --domain "$domain" > "$w/victim.log" 2>&1 &
cpid=$!
for _ in $(seq 1 2000); do [ "$(lines "$w/victim/generations.jsonl")" -ge 2 ] && break; sleep 0.01; done
kill -0 "$cpid" 2>/dev/null || fail "the run ended before its worker was killed"
kill -9 "$victim"
wait "$cpid" || fail "run with a killed worker"
same "$w/victim"
echo "ok: worker killed mid-run"

# The coordinator SIGKILLed mid-run and resumed; the workers stay up.
"$coord" "$exp" --out "$w/resumed" --workers --domain "$domain" > "$w/resumed1.log" 2>&1 &
cpid=$!
for _ in $(seq 1 2000); do [ "$(lines "$w/resumed/generations.jsonl")" -ge 3 ] && break; sleep 0.01; done
kill -0 "$cpid" 2>/dev/null || fail "the run ended before the coordinator was killed"
kill -9 "$cpid"; wait "$cpid" 2>/dev/null || true
# A resume that has not finished in 240 s (a tiny run takes seconds) hung once
# in 18 runs under heavy load (issue 17): leave the stacks of both processes.
"$coord" "$exp" --resume "$w/resumed" --workers --domain "$domain" > "$w/resumed2.log" 2>&1 &
cpid=$!
for _ in $(seq 1 2400); do kill -0 "$cpid" 2>/dev/null || break; sleep 0.1; done
if kill -0 "$cpid" 2>/dev/null; then
  for who in "coordinator:$cpid" "survivor:$survivor"; do
    echo "== stacks of the $who"
    gdb -p "${who#*:}" -batch -ex "thread apply all bt" 2>&1 | grep -E "^Thread|^#" | head -n 150 || true
  done >&2
  kill -9 "$cpid"
  fail "the resumed coordinator did not finish in 240 s"
fi
wait "$cpid" || fail "resume over DDS"
same "$w/resumed"
echo "ok: coordinator killed and resumed"
stop_workers

# SIGTERM while waiting for workers that never come: exits 130 at once, naming why.
"$coord" "$exp" --out "$w/nobody" --workers --min-workers 2 --domain "$domain" > "$w/nobody.log" 2>&1 &
cpid=$!
for _ in $(seq 1 500); do grep -q "waiting for workers" "$w/nobody.log" && break; sleep 0.01; done
kill -TERM "$cpid"
rc=0; timeout 10 tail --pid="$cpid" -f /dev/null || fail "SIGTERM did not stop a coordinator waiting for workers"
wait "$cpid" || rc=$?
[ "$rc" = 130 ] || fail "a coordinator stopped while waiting for workers exited $rc, not 130"
grep -q "stopped while waiting for workers" "$w/nobody.log" || fail "no message on a stop while waiting for workers"
echo "ok: SIGTERM while waiting for workers"
echo "1 passed, 0 failed"
