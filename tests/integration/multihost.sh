#!/usr/bin/env bash
# privflock across hosts: a coordinator host, two worker hosts and a
# discovery-server host, each a set of private namespaces (own network stack
# with eth0 on a private bridge, own /dev/shm, own hostname; nshosts.sh), so
# everything crosses the "network" over UDP and nothing leaves this machine.
# Workers are started and stopped with deploy/launch-workers.sh over an
# ssh stand-in (nshost-ssh). Scenarios:
#   1. LAN profile, multicast discovery over the bridge (and N = 50 robots:
#      results of 72 KB, fragmented over UDP)
#   2. a worker host's link cut mid-run, then plugged back in
#   3. Discovery Server on the fourth host, multicast off everywhere
#   4. DDS Security (a PKI made by deploy/security/make-pki.sh): over the LAN
#      profile, and with multicast off over deploy/fastdds/unicast-peers.xml
#      (addresses filled in); plain monitors see nothing
# Every run's generations.jsonl, discriminator.bin and summary.json must equal
# the in-process run's. Run it inside a private network namespace (make test
# does); exits 77 (skipped) when namespaces cannot be made here.
# Usage: multihost.sh FLOCK_COORDINATOR FLOCK_WORKER FLOCK_MONITOR EXPERIMENT.json DOMAIN REPO_DIR
set -euo pipefail
abs() { realpath -e "$1" || { echo "FAIL: no such file $1" >&2; exit 1; }; }
coord="$(abs "$1")"; worker="$(abs "$2")"; monitor="$(abs "$3")"; exp="$(abs "$4")"; domain="$5"; repo="$(abs "$6")"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
launch="$repo/deploy/launch-workers.sh"
lan="$repo/deploy/fastdds/lan.xml"
dsc="$repo/deploy/fastdds/discovery-client.xml"
dss="$repo/deploy/fastdds/discovery-server.xml"
source "$here/nshosts.sh"

skip() { echo "SKIP: $*" >&2; exit 77; }
[ "$(id -u)" = 0 ] || skip "needs root to create network, mount and UTS namespaces (uid $(id -u))"
for tool in unshare nsenter ip; do command -v "$tool" > /dev/null || skip "$tool is not installed"; done
unshare -n -m -u --propagation private sh -c 'mount -t tmpfs tmpfs /dev/shm && ip link add b0 type bridge && ip link add v0 type veth peer name v1' \
  2> /tmp/privflock-mh-probe.$$ || { r="$(cat /tmp/privflock-mh-probe.$$)"; rm -f /tmp/privflock-mh-probe.$$; skip "cannot build namespace hosts here: $r"; }
rm -f /tmp/privflock-mh-probe.$$
command -v fast-discovery-server > /dev/null || { echo "FAIL: fast-discovery-server (Fast DDS tools) is not installed" >&2; exit 1; }

w="$(mktemp -d /tmp/privflock-mh.XXXXXX)"
t0=$(date +%s)
cleanup() { ns_cleanup; rm -rf "$w"; }
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  for f in "$w"/*.log "$w"/state/*.log; do [ -f "$f" ] && { echo "== $f"; tail -n 8 "$f"; }; done >&2
  exit 1
}
step() { echo "ok: $* ($(( $(date +%s) - t0 )) s)"; }
same() {  # same DIR: outputs equal the in-process run's
  for f in generations.jsonl discriminator.bin summary.json; do
    cmp -s "$w/local/$f" "$1/$f" || fail "$f of $1 differs from the in-process run"
  done
}
lines() { if [ -f "$1" ]; then wc -l < "$1"; else echo 0; fi; }
rx_bytes() { ns_exec "$1" awk '/eth0:/ { sub(/.*eth0:/, ""); print $1 }' /proc/net/dev; }
seen_workers() {  # seen_workers HOST [ENV...]: worker ids flock-monitor on HOST sees alive (sorted, space-separated)
  local h="$1"; shift
  ns_exec "$h" env "$@" "$monitor" --once --json --timeout 4 --settle 1 2> /dev/null |
    python3 -c 'import json,sys; d=json.load(sys.stdin); print(" ".join(sorted(x["worker_id"] for x in d["workers"] if x["presence"]=="alive")))' \
    2> /dev/null || true
}
workers_used() { python3 -c 'import json,sys; print(" ".join(sorted({json.loads(l).get("worker","") for l in open(sys.argv[1])})))' "$1"; }
ssh_shim="$here/nshost-ssh $w"
launch() { "$launch" "$w/hosts.txt" --ssh "$ssh_shim" --domain "$domain" --worker "$worker" --state-dir "$w/state" --lease 2 "$@"; }
# coord_run OUTDIR LOG CMD...: runs a coordinator; a timeout with endpoints
# still unmatched (the discovery race common/dds.hpp describes) says so.
coord_run() {
  local out="$1" log="$2"; shift 2
  local rc=0
  "$@" > "$log" 2>&1 || rc=$?
  if [ "$rc" = 124 ] && grep -q "unmatched" "$log"; then
    echo "discovery stall in $out: $(grep -m1 unmatched "$log")" >&2
  fi
  return "$rc"
}

"$coord" "$exp" --out "$w/local" --local-threads 2 > "$w/local.log" 2>&1 || fail "in-process run"
flights=$(lines "$w/local/flights.jsonl")

ns_init "$w" || fail "cannot create the switch namespace"
ns_host coord 10.77.0.1/24 && ns_host w1 10.77.0.11/24 && ns_host w2 10.77.0.12/24 && ns_host ds 10.77.0.4/24 ||
  fail "cannot create the namespace hosts"
# The hosts are separate machines: own hostname, own /dev/shm, reachable only over the bridge.
[ "$(ns_exec w1 hostname)" = w1 ] || fail "w1 does not have its own hostname"
ns_exec w1 sh -c 'echo x > /dev/shm/privflock-mh-probe' && ! ns_exec w2 test -e /dev/shm/privflock-mh-probe ||
  fail "w1 and w2 share /dev/shm"
printf '# multihost test hosts\nw1   1   # one slot\nw2\n' > "$w/hosts.txt"
step "4 hosts on bridge 10.77.0.0/24"

# --- 1. LAN: multicast discovery --------------------------------------------
out="$(launch --slots 1 --profile "$lan")" || fail "launch-workers: $out"
echo "$out"
# launch-workers starts one worker per listed host and says so.
[ "$(grep -c ': started' <<< "$out")" = 2 ] || fail "launch-workers did not start 2 workers: $out"
out="$(launch --slots 1 --profile "$lan")" || fail "launch-workers (again): $out"
# Idempotent: a second launch leaves the running workers alone.
[ "$(grep -c ': already running' <<< "$out")" = 2 ] || fail "second launch-workers was not idempotent: $out"
out="$(launch --status)" || fail "launch-workers --status: $out"
# --status reports both workers running.
[ "$(grep -c ': running' <<< "$out")" = 2 ] || fail "--status: $out"

# flock-monitor on the coordinator host sees both remote workers (--domain/--profile flags).
seen="$(ns_exec coord "$monitor" --once --json --domain "$domain" --profile "$lan" --timeout 10 2>/dev/null |
  python3 -c 'import json,sys; print(" ".join(sorted(x["worker_id"] for x in json.load(sys.stdin)["workers"])))')" || true
[ "$seen" = "w1 w2" ] || fail "monitor with --profile lan.xml saw '$seen', not 'w1 w2'"
# The same through FLOCK_DOMAIN and FASTRTPS_DEFAULT_PROFILES_FILE instead of flags.
seen="$(seen_workers coord FLOCK_DOMAIN="$domain" FASTRTPS_DEFAULT_PROFILES_FILE="$lan")"
[ "$seen" = "w1 w2" ] || fail "monitor with FLOCK_DOMAIN + FASTRTPS_DEFAULT_PROFILES_FILE saw '$seen'"
# The domain is honoured: on another domain there is nobody.
seen="$(seen_workers coord FLOCK_DOMAIN=$((domain + 1)) FASTRTPS_DEFAULT_PROFILES_FILE="$lan")"
[ -z "$seen" ] || fail "monitor on domain $((domain + 1)) saw '$seen'"
# Without a profile the built-in loopback-only transports cannot reach other hosts.
seen="$(seen_workers coord FLOCK_DOMAIN="$domain")"
[ -z "$seen" ] || fail "loopback-only monitor saw remote workers '$seen'"
# flock-worker too takes its domain and profile from FLOCK_DOMAIN and FASTRTPS_DEFAULT_PROFILES_FILE.
ns_start w1 env FLOCK_DOMAIN=$((domain + 2)) FASTRTPS_DEFAULT_PROFILES_FILE="$lan" "$worker" --slots 1 --name envprobe \
  > "$w/envprobe.log" 2>&1
probe=$ns_started
seen="$(seen_workers coord FLOCK_DOMAIN=$((domain + 2)) FASTRTPS_DEFAULT_PROFILES_FILE="$lan")"
kill -TERM "$probe"; wait "$probe" 2>/dev/null || true
[ "$seen" = envprobe ] || fail "a worker configured by environment only was not seen on domain $((domain + 2)) ('$seen')"
step "LAN discovery: launch, idempotent relaunch, monitor, domain and profile selection"

rx0=$(rx_bytes coord)
s=$(date +%s)
coord_run "$w/lan" "$w/lan.log" ns_exec coord timeout 60 "$coord" "$exp" --out "$w/lan" --workers --min-workers 2 --domain "$domain" --profile "$lan" ||
  fail "run over lan.xml"
# The LAN run is identical to the in-process run.
same "$w/lan"
# Both worker hosts flew flights.
[ "$(workers_used "$w/lan/flights.jsonl")" = "w1 w2" ] || fail "flights were not spread over w1 and w2"
# The results crossed the bridge (UDP, no shared memory): at least 60 samples x 9 robots x 12 bytes per flight.
rx=$(( $(rx_bytes coord) - rx0 ))
[ "$rx" -gt $(( flights * 6480 )) ] || fail "only $rx bytes reached the coordinator host for $flights flights"
step "LAN run identical in $(( $(date +%s) - s )) s ($rx bytes received over UDP)"

# --- 1b. large results over UDP: N = 50 robots --------------------------------
# 50 robots x 120 observation samples x 3 floats = 72 KB per result (26 KB for
# N = 9 at the default durations), more than one 64 KB UDP datagram, so every
# result is fragmented. (Default durations, 144 KB: deploy/README.md "Large results".)
cat > "$w/n50.json" <<'JSON'
{ "name": "n50udp", "seed": 5,
  "flight": { "robots": 50, "flocking_s": 80, "settle_s": 20 },
  "ga": { "population": 4, "generations": 1 },
  "discriminator": { "train_flights": 8 },
  "pretrain": { "flights": 4, "epochs": 1 } }
JSON
"$coord" "$w/n50.json" --out "$w/n50-local" --local-threads 2 > "$w/n50-local.log" 2>&1 || fail "in-process N = 50 run"
rx0=$(rx_bytes coord)
s=$(date +%s)
coord_run "$w/n50" "$w/n50.log" ns_exec coord timeout 90 "$coord" "$w/n50.json" --out "$w/n50" --workers --domain "$domain" --profile "$lan" ||
  fail "N = 50 run over lan.xml"
rx=$(( $(rx_bytes coord) - rx0 )); n50=$(lines "$w/n50/flights.jsonl")
# The N = 50 run over UDP is identical to its in-process run ...
for f in generations.jsonl discriminator.bin summary.json; do
  cmp -s "$w/n50-local/$f" "$w/n50/$f" || fail "N = 50: $f differs from the in-process run"
done
# ... and its 72 KB results really crossed the bridge.
[ "$rx" -gt $(( n50 * 72000 )) ] || fail "N = 50: only $rx bytes reached the coordinator host for $n50 flights"
step "N = 50 over UDP identical in $(( $(date +%s) - s )) s ($n50 flights, $rx bytes received)"

# --- 2. a worker host's link cut mid-run ------------------------------------
ns_start coord timeout 120 "$coord" "$exp" --out "$w/cut" --workers --min-workers 2 --domain "$domain" --profile "$lan" > "$w/cut.log" 2>&1
cpid=$ns_started
for _ in $(seq 1 3000); do [ "$(lines "$w/cut/generations.jsonl")" -ge 2 ] && break; sleep 0.01; done
ns_link w2 down
s=$(date +%s)
wait "$cpid" || fail "run with w2's link cut"
# The run completes identically without w2.
same "$w/cut"
# The coordinator noticed that w2 was lost ...
grep -q "worker 'w2' lost" "$w/cut.log" || fail "the coordinator never lost w2"
# ... and its task went to w1 (a second attempt recorded).
grep -q '"attempts":2' "$w/cut/flights.jsonl" || fail "no task of w2 was dispatched again"
step "link cut: w2 lost, its task re-dispatched, identical run ($(( $(date +%s) - s )) s after the cut)"

ns_link w2 up
for _ in $(seq 1 20); do [ "$(seen_workers coord FLOCK_DOMAIN="$domain" FASTRTPS_DEFAULT_PROFILES_FILE="$lan")" = "w1 w2" ] && break; sleep 0.5; done
# w2 is seen again once its link is back (the worker process survived the outage).
[ "$(seen_workers coord FLOCK_DOMAIN="$domain" FASTRTPS_DEFAULT_PROFILES_FILE="$lan")" = "w1 w2" ] ||
  fail "w2 not seen after its link came back"
# A following run, configured only through FLOCK_DOMAIN + FASTRTPS_DEFAULT_PROFILES_FILE, is identical and gives work to w2 again.
coord_run "$w/rejoin" "$w/rejoin.log" ns_exec coord env FLOCK_DOMAIN="$domain" FASTRTPS_DEFAULT_PROFILES_FILE="$lan" \
  timeout 60 "$coord" "$exp" --out "$w/rejoin" --workers --min-workers 2 || fail "run after w2 came back"
same "$w/rejoin"
[ "$(workers_used "$w/rejoin/flights.jsonl")" = "w1 w2" ] || fail "w2 got no work after rejoining"
step "w2 back: seen by flock-monitor and flying flights of the next run"

out="$(launch --stop)" || fail "launch-workers --stop: $out"
echo "$out"
# --stop stops both workers.
[ "$(grep -c ': stopped' <<< "$out")" = 2 ] || fail "--stop: $out"
# ... and they are gone (pid files and processes).
! launch --status > /dev/null || fail "workers still running after --stop"
[ -z "$(ls "$w"/state/*.pid 2>/dev/null)" ] || fail "pid files left after --stop"
step "launch-workers --stop"

# --- 4a. DDS Security over the LAN profile -----------------------------------
"$repo/deploy/security/make-pki.sh" "$w/pki" --coordinators 1 --workers 2 --monitors 1 > "$w/pki.log" 2>&1 ||
  fail "make-pki.sh"
# Each host gets its node's folder (the hosts share this file system; deploy/README.md copies them).
mkdir -p "$w/sec"
cp -r "$w/pki/nodes/worker-1" "$w/sec/w1"; cp -r "$w/pki/nodes/worker-2" "$w/sec/w2"
cp -r "$w/pki/nodes/coordinator-1" "$w/sec/coord"; cp -r "$w/pki/nodes/monitor-1" "$w/sec/monitor"
secure_seen() {  # secure_seen PROFILE: worker ids a secure flock-monitor on coord sees alive
  ns_exec coord "$monitor" --once --json --domain "$domain" --profile "$1" --security "$w/sec/monitor" --timeout 6 --settle 1 \
    2> /dev/null | python3 -c 'import json,sys; d=json.load(sys.stdin); print(" ".join(sorted(x["worker_id"] for x in d["workers"] if x["presence"]=="alive")))' \
    2> /dev/null || true
}
out="$(launch --slots 1 --profile "$lan" --security "$w/sec/%h")" || fail "launch-workers --security: $out"
[ "$(grep -c ': started' <<< "$out")" = 2 ] || fail "launch-workers --security did not start 2 workers: $out"
seen="$(secure_seen "$lan")"
[ "$seen" = "w1 w2" ] || fail "a secure monitor over lan.xml saw '$seen', not 'w1 w2'"
seen="$(seen_workers coord FLOCK_DOMAIN="$domain" FASTRTPS_DEFAULT_PROFILES_FILE="$lan")"
[ -z "$seen" ] || fail "a plain monitor saw the secure workers '$seen'"
s=$(date +%s)
coord_run "$w/sec-lan" "$w/sec-lan.log" ns_exec coord timeout 60 "$coord" "$exp" --out "$w/sec-lan" --workers --min-workers 2 \
  --domain "$domain" --profile "$lan" --security "$w/sec/coord" || fail "secure run over lan.xml"
same "$w/sec-lan"
[ "$(workers_used "$w/sec-lan/flights.jsonl")" = "w1 w2" ] || fail "secure flights were not spread over w1 and w2"
out="$(launch --stop)" || fail "launch-workers --stop (secure): $out"
step "secure LAN run identical in $(( $(date +%s) - s )) s; a plain monitor saw nothing"

# --- 3. Discovery Server, multicast off --------------------------------------
for h in coord w1 w2 ds; do ns_multicast "$h" off; done
# With multicast off, multicast discovery (lan.xml) finds nobody.
ns_start w1 "$worker" --slots 1 --domain "$domain" --profile "$lan" --name probe > "$w/probe.log" 2>&1
probe=$ns_started
seen="$(seen_workers coord FLOCK_DOMAIN="$domain" FASTRTPS_DEFAULT_PROFILES_FILE="$lan")"
kill -TERM "$probe"; wait "$probe" 2>/dev/null || true
[ -z "$seen" ] || fail "multicast still works after turning it off (saw '$seen')"

# --- 4b. DDS Security with multicast off: unicast peers ------------------------
sed -e 's|192.0.2.10|10.77.0.1|; s|192.0.2.11|10.77.0.11|; s|192.0.2.12|10.77.0.12|' \
  "$repo/deploy/fastdds/unicast-peers.xml" > "$w/peers.xml"
out="$(launch --slots 1 --profile "$w/peers.xml" --security "$w/sec/%h")" || fail "launch-workers (unicast peers): $out"
[ "$(grep -c ': started' <<< "$out")" = 2 ] || fail "launch-workers (unicast peers) did not start 2 workers: $out"
seen="$(secure_seen "$w/peers.xml")"
[ "$seen" = "w1 w2" ] || fail "a secure monitor over unicast-peers.xml saw '$seen', not 'w1 w2'"
s=$(date +%s)
coord_run "$w/sec-peers" "$w/sec-peers.log" ns_exec coord timeout 60 "$coord" "$exp" --out "$w/sec-peers" --workers \
  --min-workers 2 --domain "$domain" --profile "$w/peers.xml" --security "$w/sec/coord" || fail "secure run over unicast peers"
same "$w/sec-peers"
[ "$(workers_used "$w/sec-peers/flights.jsonl")" = "w1 w2" ] || fail "secure flights (unicast peers) not spread over w1 and w2"
out="$(launch --stop)" || fail "launch-workers --stop (unicast peers): $out"
step "secure run with multicast off over unicast-peers.xml identical in $(( $(date +%s) - s )) s"

ns_start ds fast-discovery-server -i 0 -l 10.77.0.4 -p 11811 -x "$dss" > "$w/ds.log" 2>&1
ds_pid=$ns_started
ds_env="ROS_DISCOVERY_SERVER=10.77.0.4:11811"
out="$(launch --slots 1 --profile "$dsc" --discovery-server 10.77.0.4:11811)" || fail "launch-workers (discovery server): $out"
# Started as clients of the server.
[ "$(grep -c ': started' <<< "$out")" = 2 ] || fail "launch-workers did not start 2 clients: $out"
# The coordinator host finds both workers through the server ...
seen="$(seen_workers coord FLOCK_DOMAIN="$domain" FASTRTPS_DEFAULT_PROFILES_FILE="$dsc" "$ds_env")"
[ "$seen" = "w1 w2" ] || fail "monitor via the discovery server saw '$seen'"
# ... and without ROS_DISCOVERY_SERVER the client profile finds nobody (no silent multicast fall-back).
seen="$(seen_workers coord FLOCK_DOMAIN="$domain" FASTRTPS_DEFAULT_PROFILES_FILE="$dsc")"
[ -z "$seen" ] || fail "discovery-client.xml without a server saw '$seen'"
s=$(date +%s)
coord_run "$w/ds" "$w/ds-run.log" ns_exec coord env "$ds_env" timeout 60 "$coord" "$exp" --out "$w/ds" --workers --min-workers 2 --domain "$domain" --profile "$dsc" ||
  fail "run via the discovery server"
# The Discovery Server run is identical to the in-process run, on both workers.
same "$w/ds"
[ "$(workers_used "$w/ds/flights.jsonl")" = "w1 w2" ] || fail "flights were not spread over w1 and w2 (discovery server)"
step "Discovery Server run identical in $(( $(date +%s) - s )) s"

out="$(launch --stop)" || fail "launch-workers --stop: $out"
[ "$(grep -c ': stopped' <<< "$out")" = 2 ] || fail "--stop (discovery server): $out"
kill -TERM "$ds_pid"
for _ in $(seq 1 50); do kill -0 "$ds_pid" 2>/dev/null || break; sleep 0.1; done
# The discovery server (the real process, not a wrapper) stops on SIGTERM.
! kill -0 "$ds_pid" 2>/dev/null || fail "fast-discovery-server ignored SIGTERM"
step "stopped workers and discovery server"
echo "1 passed, 0 failed ($(( $(date +%s) - t0 )) s)"
