#!/usr/bin/env bash
# Scale benchmark (issue 16): a population-200 run (tests/bench/scale200.json,
# tiny flights) on N spawned single-slot flock-worker processes (default 64) on
# this machine, on the built-in loopback transports and through a Discovery
# Server on 127.0.0.1, next to the same run on K workers (default 4). Prints,
# per transport: the time until all workers were ready (target < 10 s for 64),
# the coordinator's CPU time and peak RSS and what each worker beyond K adds to
# them, flights per worker (min / mean / max), and the machine's load. The
# outputs of every run are compared with the in-process run (a difference fails).
# Run inside a private network namespace:
#   tests/netns-run.sh tests/bench/scale_bench.sh [BUILD] [N] [K]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$here/build}"; n="${2:-64}"; k="${3:-4}"
coord="$build/coordinator/flock-coordinator"
exp="$here/tests/bench/scale200.json"
dsc="$here/deploy/fastdds/discovery-client.xml"; dss="$here/deploy/fastdds/discovery-server.xml"
domain="${BENCH_DOMAIN:-218}"; ds_port=11912  # domains 218, 219
w="$(mktemp -d /tmp/privflock-scale-bench.XXXXXX)"
ds_pid=""
cleanup() { [ -n "$ds_pid" ] && kill -TERM "$ds_pid" 2>/dev/null; sleep 0.2; rm -rf "$w"; }
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$coord" "$exp" --out "$w/local" --local-threads 2 > "$w/local.log" 2>&1 || fail "in-process run"

# run NAME WORKERS [coordinator args...]: prints "ready_s cpu_s rss_kb wall_s lo mean hi used"
run() {
  local name="$1" workers="$2"; shift 2
  /usr/bin/time -f "%U %S %M %e" -o "$w/$name.time" "$coord" "$exp" --out "$w/$name" --spawn-workers "$workers" \
    --worker-slots 1 "$@" > "$w/$name.log" 2>&1 || { tail -20 "$w/$name.log" >&2; fail "$name"; }
  for f in generations.jsonl discriminator.bin pretrain.json summary.json champions/min_F.csv; do
    cmp -s "$w/local/$f" "$w/$name/$f" || fail "$f of $name differs from the in-process run"
  done
  local ready
  ready="$(grep -o '[0-9]* worker(s) ready after [0-9.]* s' "$w/$name.log" | head -1)"
  [ "${ready%% *}" = "$workers" ] || fail "$name: '$ready', want $workers ready"
  # The coordinator's own CPU and peak RSS (time(1) would add the workers it reaped).
  read -r u s m e < "$w/$name.time"
  local own
  own="$(grep -o 'coordinator process: CPU [0-9.]* s .* peak RSS [0-9.]* MB' "$w/$name.log")" || fail "$name: no usage line"
  u="$(awk '{print $4}' <<< "$own")"; s=0; m="$(awk '{print $(NF-1) * 1024}' <<< "$own")"
  local fair
  fair="$(python3 - "$w/$name/flights.jsonl" <<'PY'
import json, sys, collections
c = collections.Counter(json.loads(l).get("worker", "") for l in open(sys.argv[1]))
c.pop("local", None); c.pop("", None)
v = list(c.values()) or [0]
print(min(v), round(sum(v) / len(v), 1), max(v), len(c))
PY
)"
  echo "$(awk '{print $(NF-1)}' <<< "$ready") $(awk -v u="$u" -v s="$s" 'BEGIN{print u+s}') $m $e $fair"
}

report() {  # report LABEL FEW_FIGURES MANY_FIGURES
  read -r r1 c1 m1 e1 lo1 mean1 hi1 used1 <<< "$2"
  read -r r2 c2 m2 e2 lo2 mean2 hi2 used2 <<< "$3"
  awk -v l="$1" -v n="$n" -v k="$k" -v r1="$r1" -v c1="$c1" -v m1="$m1" -v e1="$e1" -v r2="$r2" -v c2="$c2" \
      -v m2="$m2" -v e2="$e2" -v lo="$lo2" -v mean="$mean2" -v hi="$hi2" -v used="$used2" 'BEGIN {
    printf "%s, %d workers: all ready after %.2f s (target < 10 s: %s); run %.1f s wall\n", l, n, r2, r2 < 10 ? "met" : "MISSED", e2
    printf "  coordinator CPU %.2f s, peak RSS %.1f MB (with %d workers: %.2f s, %.1f MB, ready after %.2f s)\n", c2, m2 / 1024, k, c1, m1 / 1024, r1
    printf "  per worker beyond %d: %.1f ms coordinator CPU, %.0f KB coordinator RSS\n", k, (c2 - c1) * 1000 / (n - k), (m2 - m1) / (n - k)
    printf "  flights per worker (population 200): min %d, mean %s, max %d over %d workers\n", lo, mean, hi, used
  }'
}

echo "machine: $(nproc) cores; load before: $(cut -d' ' -f1-3 /proc/loadavg)"
few="$(run loop-few "$k" --domain "$domain")"
many="$(run loop-many "$n" --domain "$domain")"
report "loopback (built-in)" "$few" "$many"

command -v fast-discovery-server > /dev/null || fail "fast-discovery-server (Fast DDS tools) is not installed"
fast-discovery-server -i 0 -l 127.0.0.1 -p "$ds_port" -x "$dss" > "$w/ds-server.log" 2>&1 &
ds_pid=$!
disown "$ds_pid"  # its abort on SIGTERM is not worth a job message
export ROS_DISCOVERY_SERVER="127.0.0.1:$ds_port"
few="$(run ds-few "$k" --domain "$((domain + 1))" --profile "$dsc")"
many="$(run ds-many "$n" --domain "$((domain + 1))" --profile "$dsc")"
report "Discovery Server" "$few" "$many"
echo "outputs of all four runs identical to the in-process run; load after: $(cut -d' ' -f1-3 /proc/loadavg)"
