#!/usr/bin/env bash
# A mixed pool (issue 16): one normal flock-worker and one whose calibration
# digest differs (PRIVFLOCK_TEST_PERTURB_DIGEST=1, as another CPU family or
# build would give). The coordinator refuses the odd one: it says so once in
# its log and in its waiting reasons, flock-monitor names it (JSON, dashboard,
# --follow), it flies nothing, and the run's outputs are byte-identical to the
# in-process run. Also: the digest does not depend on glibc's CPU-dependent
# libm code (GLIBC_TUNABLES forcing the SSE2 paths changes nothing).
# Usage: mixed_pool.sh FLOCK_COORDINATOR FLOCK_WORKER FLOCK_MONITOR EXPERIMENT.json DOMAIN
# Runs inside a private network namespace (re-execs through tests/netns-run.sh when not in one yet).
set -euo pipefail
coord=$1 worker=$2 mon=$3 exp=$4 d=$5
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [ "${PRIVFLOCK_IN_NETNS:-}" != 1 ] && [ -z "${FASTRTPS_DEFAULT_PROFILES_FILE:-}" ]; then
  exec "$here/../netns-run.sh" "$0" "$@"
fi
command -v jq >/dev/null || { echo "SKIP: jq is not installed"; exit 77; }
w="$(mktemp -d /tmp/privflock-mixed.XXXXXX)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  fastdds shm clean >/dev/null 2>&1 || true
  rm -rf "$w"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; for f in "$w"/*.log; do echo "== $f"; tail -n 8 "$f"; done >&2; exit 1; }
# wait_for PATTERN FILE SECONDS: until grep -E finds PATTERN in FILE.
wait_for() {
  local end=$(( $(date +%s) + $3 ))
  while [ "$(date +%s)" -le "$end" ]; do
    grep -qE "$1" "$2" 2>/dev/null && return 0
    sleep 0.05
  done
  fail "'$1' did not appear in $2 within $3 s"
}
check() { jq -e "$2" "$1" >/dev/null || { cat "$1" >&2; fail "jq '$2' is not true"; }; }
digest_of() { sed -n 's/^calibration digest: //p'; }

# The digests, without DDS: the perturbed one differs; forcing glibc's
# non-FMA code paths (on a CPU that has FMA) does not change the real one.
good=$("$worker" --calibration | digest_of)
odd=$(PRIVFLOCK_TEST_PERTURB_DIGEST=1 "$worker" --calibration 2>/dev/null | digest_of)
sse2=$(GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA "$worker" --calibration | digest_of)
[[ "$good" =~ ^[0-9a-f]{16}$ ]] || fail "flock-worker --calibration printed no digest ('$good')"
[ "$odd" != "$good" ] || fail "PRIVFLOCK_TEST_PERTURB_DIGEST=1 did not change the digest"
[ "$sse2" = "$good" ] || fail "the digest depends on glibc's CPU-dependent code: $sse2 with -AVX2,-FMA, $good without"
echo "ok: digest $good (the same with glibc's FMA code paths off), perturbed $odd"

"$coord" "$exp" --out "$w/local" --local-threads 2 > "$w/local.log" 2>&1 || fail "in-process run"

"$mon" --follow --domain "$d" > "$w/follow.log" 2>/dev/null &
pids+=($!)
"$worker" --slots 1 --domain "$d" --name good --lease 2 > "$w/good.log" 2>&1 &
pids+=($!)
PRIVFLOCK_TEST_PERTURB_DIGEST=1 "$worker" --slots 1 --domain "$d" --name odd --lease 2 > "$w/odd.log" 2>&1 &
pids+=($!)
wait_for "joined DDS domain" "$w/good.log" 20
wait_for "joined DDS domain .*calibration digest $odd" "$w/odd.log" 20

# A coordinator that wants 2 workers waits: the odd one never counts. While it
# waits, its log and flock-monitor say why.
"$coord" "$exp" --out "$w/waiting" --workers --min-workers 2 --domain "$d" > "$w/waiting.log" 2>&1 &
cpid=$!
pids+=($cpid)
wait_for "worker 'odd' incompatible: digest $odd ≠ coordinator's $good" "$w/waiting.log" 20
wait_for "waiting for workers .*'odd': incompatible \(digest $odd ≠ $good\)" "$w/waiting.log" 20
# --settle 3: under load 1 s without news can come before every worker and writer is in
"$mon" --once --json --domain "$d" --lease 2 --timeout 10 --settle 3 > "$w/snapshot.json"
check "$w/snapshot.json" "(.runs | length) == 1 and .runs[0].phase == \"starting\"
                          and .runs[0].calibration_digest == \"$good\" and .runs[0].incompatible_workers == [\"odd\"]"
check "$w/snapshot.json" "[.workers[] | select(.worker_id == \"odd\")][0] | .calibration_digest == \"$odd\"
                          and (.incompatible_runs | length) == 1"
check "$w/snapshot.json" "[.workers[] | select(.worker_id == \"good\")][0] | .calibration_digest == \"$good\"
                          and .incompatible_runs == []"
"$mon" --once --ascii --domain "$d" --lease 2 --timeout 10 --settle 3 > "$w/dashboard.txt"
grep -q "calibration digest $good" "$w/dashboard.txt" || { cat "$w/dashboard.txt"; fail "the dashboard shows no run digest"; }
grep -q "! incompatible: odd (digest $odd != $good)" "$w/dashboard.txt" \
  || { cat "$w/dashboard.txt"; fail "the dashboard does not name the incompatible worker"; }
grep -qE '^odd .* incompatible$' "$w/dashboard.txt" || { cat "$w/dashboard.txt"; fail "odd's state is not 'incompatible'"; }
cat "$w/dashboard.txt"
kill -TERM "$cpid"
rc=0; wait "$cpid" || rc=$?
[ "$rc" = 130 ] || fail "the waiting coordinator exited $rc on SIGTERM, not 130"
echo "ok: a coordinator waiting for 2 workers names the incompatible one (log, monitor JSON and dashboard)"

# The run on the mixed pool: only the good worker flies, the outputs are the in-process run's.
"$coord" "$exp" --out "$w/pool" --workers --domain "$d" > "$w/pool.log" 2>&1 || fail "run on the mixed pool"
for f in generations.jsonl discriminator.bin pretrain.json summary.json champions/min_F.csv; do
  cmp -s "$w/local/$f" "$w/pool/$f" || fail "$f of the mixed-pool run differs from the in-process run"
done
[ "$(grep -c "worker 'odd' incompatible: digest $odd" "$w/pool.log")" = 1 ] || fail "want the refusal logged once"
! grep -q "worker 'good' incompatible" "$w/pool.log" || fail "the good worker was refused"
! grep -q " started" "$w/odd.log" || fail "the incompatible worker flew a task"
grep -q " started" "$w/good.log" || fail "the good worker flew nothing"
wait_for "worker odd incompatible with run pool-[0-9a-f]+: digest $odd ≠ coordinator's $good" "$w/follow.log" 10
echo "ok: the mixed-pool run is byte-identical to the in-process run; odd flew nothing"
echo "1 passed, 0 failed"
