#!/usr/bin/env bash
# Eclipse Cyclone DDS 0.10 against the Fast DDS cluster (issue 16), one case per ctest entry:
#   cyclone_interop.sh CASE CYCLONE_PEER FLOCK_COORDINATOR FLOCK_WORKER FLOCK_MONITOR SOURCE_DIR
# CYCLONE_PEER is tests/interop/cyclone_peer.c, built from idl/*.idl by idlc.
#
#   bridge_run (domains 180 and 181): a tiny run whose only worker is a Cyclone
#     bridge: the coordinator on domain 180 sends its tasks to the bridge, which
#     hands them to a real flock-worker on domain 181 and brings the results and
#     the worker's status back (and relays the run's progress to 181). A Cyclone
#     follower on 180 records every sample of every topic. Checks: the run's
#     outputs are byte-identical to an in-process run; every field the follower
#     read agrees with the run directory (check_follow.py); flock-monitor on 181
#     sees the run through Cyclone generation by generation as 180's does; the
#     worker's dispose on stopping (Fast DDS: a key hash only) reaches Cyclone,
#     which disposes the bridged worker, and 180's monitor reports it left; a
#     Cyclone status with a wrong key is ignored by the coordinator.
#   monitor_sees_cyclone (domain 182): flock-monitor reads a RunProgress and a
#     WorkerStatus written by Cyclone (every field) and their disposes.
#   monitor_sees_cyclone_lan (domain 183): the same with Fast DDS on
#     deploy/fastdds/lan.xml and Cyclone on its defaults (multicast discovery)
#     plus GenerateKeyhash; only inside a private network namespace (skipped,
#     77, elsewhere: there multicast would leave the machine).
# Cyclone uses deploy/cyclonedds/loopback.xml except in the LAN case. Runs in a
# private network namespace (re-execs through tests/netns-run.sh when not in one).
set -euo pipefail
case_name=$1 PEER=$2 COORD=$3 WORKER=$4 MON=$5 SRC=$6
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [ "${PRIVFLOCK_IN_NETNS:-}" != 1 ] && [ -z "${FASTRTPS_DEFAULT_PROFILES_FILE:-}" ]; then
  exec "$here/../netns-run.sh" "$0" "$@"
fi
command -v jq >/dev/null || { echo "SKIP: jq is not installed"; exit 77; }
PY=/usr/bin/python3
[ -x "$PY" ] || PY=python3
export CYCLONEDDS_URI="file://$SRC/deploy/cyclonedds/loopback.xml"

tmp=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  fastdds shm clean >/dev/null 2>&1 || true
  # INTEROP_KEEP=DIR keeps the logs and records there (for debugging).
  if [ -n "${INTEROP_KEEP:-}" ]; then rm -rf "$INTEROP_KEEP"; cp -r "$tmp" "$INTEROP_KEEP"; fi
  rm -rf "$tmp"
}
trap cleanup EXIT

fail() {
  echo "FAIL ($case_name): $*" >&2
  for f in "$tmp"/*.log; do [ -f "$f" ] && { echo "--- $f:"; tail -n 15 "$f"; }; done >&2
  exit 1
}
now_ms() { echo $(( $(date +%s%N) / 1000000 )); }
# wait_for PATTERN FILE SECONDS: until grep -E finds PATTERN in FILE.
wait_for() {
  local end=$(( $(now_ms) + $3 * 1000 ))
  while [ "$(now_ms)" -lt "$end" ]; do
    grep -qE "$1" "$2" 2>/dev/null && return 0
    sleep 0.05
  done
  fail "'$1' did not appear in $2 within $3 s"
}
# stop PID: SIGTERM, then wait for it (it must exit 0).
stop() {
  kill -TERM "$1" 2>/dev/null || true
  local rc=0
  wait "$1" || rc=$?
  [ "$rc" = 0 ] || fail "process $1 exited $rc after SIGTERM"
}
# events FILE: the --follow lines without their timestamps.
events() { sed -E 's/^[^ ]+  //' "$1"; }

case "$case_name" in

bridge_run)
  A=180 B=181 name=cyclone-bridge real=real-w1
  tiny="$SRC/tests/data/tiny.json"
  "$COORD" "$tiny" --out "$tmp/local" --local-threads 2 >"$tmp/local.log" 2>&1 || fail "in-process run"

  "$MON" --follow --domain $A >"$tmp/monA.log" 2>&1 &
  pids+=($!); monA=$!
  "$MON" --follow --domain $B >"$tmp/monB.log" 2>&1 &
  pids+=($!); monB=$!
  "$PEER" follow --domain $A --out "$tmp/follow.jsonl" 2>"$tmp/follow.log" &
  pids+=($!); follower=$!
  "$WORKER" --domain $B --name $real --slots 2 --lease 2 >"$tmp/worker.log" 2>&1 &
  pids+=($!); worker=$!
  # A Cyclone status whose key is not its id's: the coordinator must ignore it
  # (it offers 4 task places that nobody would ever answer).
  "$PEER" publish --domain $A --worker cyclone-badkey --run cyclone-decoy --bad-key --seconds 6 \
    >"$tmp/badkey.jsonl" 2>"$tmp/badkey.log" &
  pids+=($!); badkey=$!
  wait_for "worker cyclone-badkey joined" "$tmp/monA.log" 20

  # The coordinator first, alone: it waits for a worker, and the follower's
  # tasks reader matches its writer before any task is sent (tasks are
  # volatile: a follower matched late misses the first ones).
  "$COORD" "$tiny" --out "$tmp/run" --workers --domain $A >"$tmp/coord.log" 2>&1 &
  pids+=($!); coord=$!
  wait_for "tasks reader matched 1 writer" "$tmp/follow.log" 20
  # The bridge relays no worker status, so the run does not start, until B's
  # monitor reads its progress writer: a monitor matched late sees only the
  # latest progress sample (seen under load: B's monitor began at generation 6).
  "$PEER" bridge --coordinator-domain $A --worker-domain $B --name $name --progress-readers 1 2>"$tmp/bridge.log" &
  pids+=($!); bridge=$!
  # The bridge relays the real worker's status: the monitor on A sees a worker named after the bridge.
  wait_for "worker $name joined" "$tmp/monA.log" 20
  wait "$coord" || fail "the run through the bridge"
  for f in generations.jsonl discriminator.bin pretrain.json summary.json champions/min_F.csv champions/min_Y.csv; do
    cmp -s "$tmp/local/$f" "$tmp/run/$f" || fail "$f differs from the in-process run's"
  done
  echo "ok: the run through the Cyclone bridge is byte-identical to the in-process run"
  grep -q "ignoring the status of worker 'cyclone-badkey'" "$tmp/coord.log" \
    || fail "the coordinator did not say it ignored the status with a wrong key"
  wait "$badkey" || fail "cyclone_peer publish failed"

  # The real worker stops cleanly: Fast DDS disposes its status with a key hash only;
  # the bridge (Cyclone) must understand it and dispose the bridged worker.
  stop "$worker"
  wait_for "worker '$real' disposed its status" "$tmp/bridge.log" 10
  wait_for "worker $name left \(disposed: clean exit\)" "$tmp/monA.log" 10
  wait_for "run [^ ]+ finished after" "$tmp/monB.log" 10
  sleep 0.5
  stop "$bridge"
  stop "$follower"
  stop "$monA"
  stop "$monB"
  cat "$tmp/bridge.log"
  grep -qE "relayed [1-9][0-9]* tasks, [1-9][0-9]* results" "$tmp/bridge.log" || fail "the bridge relayed nothing"

  # Every field the Cyclone follower read, against the run directory.
  build_id=$("$WORKER" --version | sed -n 's/^build id[: ]*//p' | head -n 1)
  "$PY" "$here/check_follow.py" "$tmp/follow.jsonl" "$tmp/run" --worker $name --worker-pid "$worker" \
    --worker-build-id "$build_id" --host "$(hostname)" --ignore-worker cyclone-badkey --ignore-run cyclone-decoy \
    || fail "check_follow.py"

  # Domain B saw the run only through Cyclone (the bridge's progress writer): the
  # same generations, with the same F and Y, as domain A.
  run_lines() { events "$1" | grep -E '^run [^ ]+ (evaluated|finished)' | grep -v cyclone-decoy; }
  run_lines "$tmp/monA.log" >"$tmp/runA.txt"
  run_lines "$tmp/monB.log" >"$tmp/runB.txt"
  [ "$(grep -c 'finished generation' "$tmp/runA.txt")" = 8 ] || { cat "$tmp/runA.txt"; fail "want 8 generation lines on A"; }
  diff "$tmp/runA.txt" "$tmp/runB.txt" >&2 || fail "domain B's monitor saw the run differently"
  grep -q "worker $real joined" "$tmp/monB.log" || fail "the real worker was not seen on B"
  echo "ok: the follower's records agree with the run directory; B's monitor saw what A's did"
  ;;

monitor_sees_cyclone | monitor_sees_cyclone_lan)
  profile=()
  if [ "$case_name" = monitor_sees_cyclone_lan ]; then
    [ "${PRIVFLOCK_IN_NETNS:-}" = 1 ] || { echo "SKIP: multicast discovery only inside a private network namespace"; exit 77; }
    d=183
    profile=(--profile "$SRC/deploy/fastdds/lan.xml")
    # Cyclone's defaults (multicast discovery on the only interface, lo) but for the key hash
    # Fast DDS needs to place a dispose (deploy/cyclonedds/loopback.xml says why).
    export CYCLONEDDS_URI='<Internal><GenerateKeyhash>true</GenerateKeyhash></Internal>'
  else
    d=182
  fi
  "$MON" --follow --domain $d "${profile[@]}" >"$tmp/follow.log" 2>&1 &
  pids+=($!); mon=$!
  "$PEER" publish --domain $d --worker cyclone-w --run cyclone-run --seconds 6 >"$tmp/published.jsonl" 2>"$tmp/peer.log" &
  pids+=($!); peer=$!
  wait_for "worker cyclone-w joined" "$tmp/follow.log" 20
  wait_for "run cyclone-run \(cyclone-experiment\) appeared" "$tmp/follow.log" 20
  "$MON" --once --json --domain $d "${profile[@]}" --timeout 10 >"$tmp/snapshot.json" || fail "flock-monitor --once"
  # Every field Cyclone wrote is what flock-monitor read.
  "$PY" - "$tmp/published.jsonl" "$tmp/snapshot.json" <<'EOF' || fail "the monitor read other values than Cyclone wrote"
import json, sys
published = [json.loads(l) for l in open(sys.argv[1])]
snap = json.load(open(sys.argv[2]))
states = ["idle", "busy", "draining", "stopped"]
phases = ["starting", "pretraining", "evolving", "finishing", "done", "failed"]
bad = []
for p in published:
    if p["topic"] == "workers":
        got = [w for w in snap["workers"] if w["worker_id"] == p["worker_id"]]
        enum_field, names = "state", states
    else:
        got = [r for r in snap["runs"] if r["run_id"] == p["run_id"]]
        enum_field, names = "phase", phases
    if len(got) != 1:
        sys.exit(f"{p['topic']}: want one entry for {p}, monitor has {len(got)}")
    got = got[0]
    for k, v in p.items():
        if k in ("topic", "valid", "instance_state", "key_ok"):
            continue
        want = names[v] if k == enum_field else v
        if k == "sequence_number":
            ok = got[k] >= want  # it kept publishing
        else:
            ok = got.get(k) == want
        if not ok:
            bad.append(f"{p['topic']}.{k}: Cyclone wrote {want!r}, flock-monitor read {got.get(k)!r}")
    print(f"{p['topic']}: {len(p) - 4} fields as written")
if bad:
    sys.exit("\n".join(bad))
EOF
  wait "$peer" || fail "cyclone_peer publish failed"
  # Cyclone's disposes reach Fast DDS.
  wait_for "worker cyclone-w left \(disposed: clean exit\)" "$tmp/follow.log" 10
  wait_for "run cyclone-run was disposed before it finished" "$tmp/follow.log" 10
  stop "$mon"
  cat "$tmp/follow.log"
  ;;

*) fail "unknown case $case_name" ;;
esac
echo "PASS ($case_name)"
