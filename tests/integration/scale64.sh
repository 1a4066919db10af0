#!/usr/bin/env bash
# 64 flock-worker processes (one slot each) on one machine (issue 16 "Scale"):
# runs on the built-in loopback transports (workers spawned by the coordinator,
# and a standing pool started before it) and through a Discovery Server
# (spawned). Checks that every
# worker becomes ready, that every worker flies flights (prints min / max per
# worker), and that the outputs are byte-identical to the in-process run.
# Prints the time until all were ready and the coordinator's own CPU and peak RSS.
# Speed targets live in tests/bench/scale_bench.sh, not here.
# Run inside a private network namespace (ctest under tests/netns-run.sh).
# Usage: scale64.sh FLOCK_COORDINATOR FLOCK_WORKER EXPERIMENT.json DOMAIN DISCOVERY_CLIENT.xml DISCOVERY_SERVER.xml [N]
#   DOMAIN: the spawned loopback run's; the Discovery Server run uses DOMAIN + 1, a
#   standing pool of N workers started before its coordinator DOMAIN + 2.
set -euo pipefail
coord="$1"; worker="$2"; exp="$3"; domain="$4"; dsc="$5"; dss="$6"; n="${7:-64}"
ds_port=11911  # not 11811: other tests of this namespace may run a server there
w="$(mktemp -d /tmp/privflock-scale.XXXXXX)"
ds_pid=""
pool=()
cleanup() {
  [ -n "$ds_pid" ] && kill -TERM "$ds_pid" 2>/dev/null || true
  for p in "${pool[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$w"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  for f in "$w"/*.log; do echo "== $f"; tail -n 15 "$f"; done >&2
  exit 1
}
same() {  # same DIR: outputs equal the in-process run's
  for f in generations.jsonl discriminator.bin pretrain.json summary.json champions/min_F.csv; do
    cmp -s "$w/local/$f" "$1/$f" || fail "$f of $1 differs from the in-process run"
  done
}
# fairness DIR: "WORKERS MIN MAX" over the flights of flights.jsonl flown by workers
fairness() {
  python3 - "$1/flights.jsonl" <<'PY'
import json, sys, collections
c = collections.Counter(json.loads(l).get("worker", "") for l in open(sys.argv[1]))
c.pop("local", None); c.pop("", None)
print(len(c), min(c.values(), default=0), max(c.values(), default=0))
PY
}
# check_run NAME LOG: every worker ready, every worker flew, outputs identical
check_run() {
  local name="$1" log="$2"
  grep -q "only .* workers ready" "$log" && fail "$name: not every worker became ready: $(grep -m1 'only .* workers ready' "$log")"
  local ready
  ready="$(grep -o '[0-9]* worker(s) ready after [0-9.]* s' "$log" | head -1)"
  [ -n "$ready" ] || fail "$name: no 'worker(s) ready' line in $log"
  [ "${ready%% *}" -ge "$n" ] || fail "$name: $ready, want $n"
  same "$w/$name"
  read -r used lo hi < <(fairness "$w/$name")
  [ "$used" = "$n" ] || fail "$name: only $used of $n workers flew flights (min $lo, max $hi per worker)"
  [ "$lo" -ge 1 ] || fail "$name: a worker flew nothing"
  echo "ok: $name: $ready; outputs identical; flights per worker min $lo max $hi over $used workers;" \
       "$(grep -o 'coordinator process: .*' "$log")"
}

"$coord" "$exp" --out "$w/local" --local-threads 2 > "$w/local.log" 2>&1 || fail "in-process run"

# The loopback cases use the built-in transports (loopback-only too), even where
# tests/netns-run.sh could not make a namespace and set loopback.xml as the default.
unset FASTRTPS_DEFAULT_PROFILES_FILE

# 1. Built-in loopback transports (no profile): SHM + UDP on 127.0.0.1.
"$coord" "$exp" --out "$w/loopback" --spawn-workers "$n" --worker-slots 1 --domain "$domain" \
  > "$w/loopback.log" 2>&1 || fail "loopback run with $n spawned workers"
check_run loopback "$w/loopback.log"

# 1b. The same with a standing pool: 64 workers started first (participant ids
# 0..63, announcing only to ids 0..3), the coordinator after them (a high id,
# announcing to 0..119): it must still find and feed them all.
for i in $(seq 1 "$n"); do
  "$worker" --slots 1 --domain "$((domain + 2))" --name "pool-$i" --lease 3 > "$w/pool-$i.wlog" 2>&1 &
  pool+=($!)
done
timeout 120 "$coord" "$exp" --out "$w/standing" --workers --min-workers "$n" --domain "$((domain + 2))" \
  > "$w/standing.log" 2>&1 || fail "standing-pool run with $n workers (exit $?; 124: still waiting after 120 s)"
for p in "${pool[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
for p in "${pool[@]}"; do wait "$p" 2>/dev/null || true; done
pool=()
check_run standing "$w/standing.log"

# 2. Discovery Server (deploy/fastdds/discovery-client.xml), the server on 127.0.0.1.
# Its clients listen on every interface: only inside a private namespace.
if [ "${PRIVFLOCK_LOOPBACK_ONLY:-}" = 1 ]; then
  echo "skipped: the Discovery Server case needs a private network namespace (tests/netns-run.sh as root)"
  echo "1 passed"
  exit 0
fi
command -v fast-discovery-server > /dev/null || fail "fast-discovery-server (Fast DDS tools) is not installed"
fast-discovery-server -i 0 -l 127.0.0.1 -p "$ds_port" -x "$dss" > "$w/ds-server.log" 2>&1 &
ds_pid=$!
ROS_DISCOVERY_SERVER="127.0.0.1:$ds_port" "$coord" "$exp" --out "$w/ds" --spawn-workers "$n" \
  --worker-slots 1 --domain "$((domain + 1))" --profile "$dsc" > "$w/ds.log" 2>&1 \
  || fail "discovery-server run with $n spawned workers"
check_run ds "$w/ds.log"
# Debian's fast-discovery-server 2.9.1 keeps Fast DDS's assertions, and one of
# them aborts it a few times in a hundred runs, as the 64 clients leave
# (deploy/README.md, section 3). A server lost before every worker was matched
# fails the checks above; one lost after the run passed is reported here.
if kill -TERM "$ds_pid" 2>/dev/null; then
  wait "$ds_pid" 2>/dev/null || true
else
  st=0; wait "$ds_pid" 2>/dev/null || st=$?
  echo "note: fast-discovery-server ended by itself (status $st) after the run passed:" \
       "$(grep -m1 -o 'Assertion.*' "$w/ds-server.log" || tail -n 1 "$w/ds-server.log")"
fi
ds_pid=""
echo "1 passed"
