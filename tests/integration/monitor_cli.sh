#!/usr/bin/env bash
# flock-monitor's process-level tests, one case per ctest entry:
#   monitor_cli.sh CASE FLOCK_MONITOR FLOCK_TEST_PUBLISHER FLOCK_WORKER FLOCK_COORDINATOR TINY_JSON
# Every case has its own DDS domain (150..169) and runs inside a private
# network namespace (re-execs through tests/netns-run.sh when not in one yet).
# Exit 0 = pass, 77 = skipped (a prerequisite is missing), else fail.
set -euo pipefail
case_name=$1 MON=$2 PUB=$3 WORKER=$4 COORD=$5 TINY=$6
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [ "${PRIVFLOCK_IN_NETNS:-}" != 1 ] && [ -z "${FASTRTPS_DEFAULT_PROFILES_FILE:-}" ]; then
  exec "$here/../netns-run.sh" "$0" "$@"
fi
command -v jq >/dev/null || { echo "SKIP: jq is not installed"; exit 77; }

tmp=$(mktemp -d)
pids=()
tmux_sock="privflock-mon-$$"
cleanup() {
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  tmux -L "$tmux_sock" kill-server 2>/dev/null || true
  fastdds shm clean >/dev/null 2>&1 || true
  rm -rf "$tmp"
}
trap cleanup EXIT

fail() { echo "FAIL ($case_name): $*" >&2; exit 1; }
# wait_for PATTERN FILE SECONDS: until grep -E finds PATTERN in FILE.
wait_for() {
  local end=$(( $(date +%s%N) + ${3%.*} * 1000000000 ))
  while [ "$(date +%s%N)" -lt "$end" ]; do
    grep -qE "$1" "$2" 2>/dev/null && return 0
    sleep 0.05
  done
  echo "--- $2:" >&2; cat "$2" >&2 || true
  fail "'$1' did not appear in $2 within $3 s"
}
# check JSON_FILE JQ_EXPR: the expression must be true.
check() { jq -e "$2" "$1" >/dev/null || { cat "$1" >&2; fail "jq '$2' is not true"; }; }
worker() {  # worker DOMAIN NAME: a real flock-worker, lease 1.5 s, log in $tmp
  "$WORKER" --domain "$1" --name "$2" --slots 1 --lease 1.5 >"$tmp/$2.log" 2>&1 &
  pids+=($!)
}
now_ms() { echo $(( $(date +%s%N) / 1000000 )); }

case "$case_name" in

late_joiner)
  # A monitor started after the run began reports the run's current generation and both workers (TRANSIENT_LOCAL).
  d=150
  "$PUB" --domain $d --run lj-run --name late-exp --generation 3 --generations-total 8 >"$tmp/pub.log" 2>&1 &
  pids+=($!)
  worker $d lj-w1; w1=$!
  worker $d lj-w2
  wait_for "joined DDS domain" "$tmp/lj-w1.log" 10
  wait_for "joined DDS domain" "$tmp/lj-w2.log" 10
  sleep 1.5
  "$MON" --once --json --domain $d --lease 1.5 --timeout 10 >"$tmp/out.json"
  check "$tmp/out.json" '.domain == 150'
  check "$tmp/out.json" '.runs | length == 1'
  check "$tmp/out.json" '.runs[0] | .run_id == "lj-run" and .experiment_name == "late-exp" and .generation == 3
                         and .generations_total == 8 and .phase == "evolving" and (.best_genetic_history | length) == 3
                         and .discriminator_held_out_accuracy == 0.35 and .discriminator_accuracy == 0.6'
  check "$tmp/out.json" '[.workers[] | select(.presence == "alive" and .lost == false)] | map(.worker_id) | sort
                         == ["lj-w1", "lj-w2"]'
  check "$tmp/out.json" ".workers[] | select(.worker_id == \"lj-w1\") | .pid == $w1 and .slots == 1
                         and .seconds_since_heard < 1.5"
  ;;

killed_worker)
  # A SIGKILLed flock-worker is reported lost within lease x 1.5 (+0.5 s margin); a SIGTERMed one as left, never lost.
  d=151
  "$MON" --follow --domain $d --lease 1.5 >"$tmp/follow.log" 2>"$tmp/follow.err" &
  pids+=($!)
  worker $d kw-victim; victim=$!
  worker $d kw-clean; clean=$!
  wait_for "worker kw-victim joined" "$tmp/follow.log" 10
  wait_for "worker kw-clean joined" "$tmp/follow.log" 10
  sleep 1
  t0=$(now_ms)
  kill -KILL "$victim"
  wait_for "worker kw-victim lost" "$tmp/follow.log" 10
  delay_ms=$(( $(now_ms) - t0 ))
  echo "kill -> lost: ${delay_ms} ms ($(grep 'kw-victim lost' "$tmp/follow.log"))"
  [ "$delay_ms" -le 2750 ] || fail "lost after ${delay_ms} ms, want <= 2750 (lease 1.5 s x 1.5 + 0.5 s)"
  kill -TERM "$clean"
  wait_for "worker kw-clean left" "$tmp/follow.log" 10
  ! grep -q "kw-clean lost" "$tmp/follow.log" || fail "a cleanly stopped worker was reported lost"
  ;;

two_runs)
  # Two runs on one domain both appear, kept apart by run id; --run shows one of them only.
  d=152
  "$PUB" --domain $d --run alpha --run beta --workers 2 >"$tmp/pub.log" 2>&1 &
  pids+=($!)
  "$MON" --once --json --domain $d --timeout 10 >"$tmp/out.json"
  check "$tmp/out.json" '.runs | map(.run_id) | sort == ["alpha", "beta"]'
  check "$tmp/out.json" '.workers | map(.worker_id) | sort == ["fake-w1", "fake-w2"]'
  "$MON" --once --json --domain $d --run beta --timeout 10 >"$tmp/beta.json"
  check "$tmp/beta.json" '.runs | map(.run_id) == ["beta"]'
  ;;

nothing_seen)
  # On an empty domain --once --json gives up after --timeout with a message on stderr and a non-zero exit.
  d=153
  t0=$(now_ms)
  rc=0
  "$MON" --once --json --domain $d --timeout 2 >"$tmp/out.json" 2>"$tmp/err.txt" || rc=$?
  took=$(( $(now_ms) - t0 ))
  [ "$rc" -ne 0 ] || fail "exit code 0 on an empty domain"
  grep -q "no runs and no workers seen on domain 153 within 2.0 s" "$tmp/err.txt" || { cat "$tmp/err.txt"; fail "message"; }
  [ ! -s "$tmp/out.json" ] || fail "printed JSON although nothing was seen"
  [ "$took" -lt 6000 ] || fail "took ${took} ms for --timeout 2"
  ;;

follow_events)
  # --follow prints timestamped lines for a run appearing, changing phase, finishing each generation (F, Y) and ending.
  d=155
  "$MON" --follow --domain $d >"$tmp/follow.log" 2>/dev/null &
  pids+=($!)
  "$MON" --follow --json --domain $d >"$tmp/follow.jsonl" 2>/dev/null &
  pids+=($!)
  "$PUB" --domain $d --run fe-run --name follow-exp --generation 0 --generations-total 3 --step 0.6 --period 0.1 \
    --wait-readers 2 \
    >"$tmp/pub.log" 2>&1 &
  pids+=($!)
  wait_for "run fe-run finished after" "$tmp/follow.log" 15
  log="$tmp/follow.log"
  grep -qE '^[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9:.]+[-+][0-9]{4}  run fe-run \(follow-exp\) appeared: pretraining' "$log" \
    || { cat "$log"; fail "no timestamped 'appeared' line"; }
  grep -q "run fe-run phase pretraining -> evolving" "$log" || { cat "$log"; fail "no phase line"; }
  grep -q "run fe-run evaluated its initial population (generation 0): best F 1, best Y 0.8" "$log" \
    || { cat "$log"; fail "no generation 0 line"; }
  for g in 1 2 3; do
    grep -q "run fe-run finished generation $g/3: best F" "$log" || { cat "$log"; fail "no generation $g line"; }
  done
  grep -q "finished generation 1/3: best F 0.5, best Y 0.4" "$log" || { cat "$log"; fail "generation 1's F / Y"; }
  wait_for '"event":"run_finished"' "$tmp/follow.jsonl" 5
  jq -e -s 'map(select(.event == "generation_finished")) | length == 4 and .[1].generation == 1
            and .[1].best_genetic_loss == 0.4 and (.[0].timestamp | test("^[0-9]{4}-"))' "$tmp/follow.jsonl" >/dev/null \
    || { cat "$tmp/follow.jsonl"; fail "JSON lines"; }
  ;;

dashboard_tmux)
  # The dashboard draws in an 80x30 tmux pane (run name, bars, workers), quits on q / Ctrl-C with exit 0 and
  # leaves the alternate screen with the cursor shown.
  command -v tmux >/dev/null || { echo "SKIP: tmux is not installed"; exit 77; }
  d=154
  "$PUB" --domain $d --run tm-run --name tmux-exp --generation 3 --generations-total 8 --workers 2 \
    >"$tmp/pub.log" 2>&1 &
  pids+=($!)
  t() { tmux -u -L "$tmux_sock" -f /dev/null "$@"; }
  # The pane runs sh: it reports the monitor's exit status and stays, so the terminal state after the
  # monitor can be read (a dead pane's cursor flag says nothing in tmux 3.3).
  t new-session -d -x 80 -y 30 -s ascii "sh -c '$MON --domain $d --ascii; echo monitor-rc=\$?; sleep 60'"
  t new-session -d -x 80 -y 30 -s utf8 \
    "sh -c 'trap : INT; LANG=C.UTF-8 LC_ALL=C.UTF-8 $MON --domain $d; echo monitor-rc=\$?; sleep 60'"
  end=$(( $(now_ms) + 10000 ))
  until t capture-pane -p -t ascii >"$tmp/ascii.txt" && grep -q "tmux-exp" "$tmp/ascii.txt" &&
        grep -q "fake-w2" "$tmp/ascii.txt"; do
    [ "$(now_ms)" -lt "$end" ] || { cat "$tmp/ascii.txt"; fail "dashboard never showed the run and workers"; }
    sleep 0.2
  done
  cat "$tmp/ascii.txt"
  grep -qE 'gens +2/8 \[#+\.+\] +25%' "$tmp/ascii.txt" || fail "no generation progress bar"
  grep -qE 'flights +[0-9]+/90 \[#+\.+\]' "$tmp/ascii.txt" || fail "no run progress bar"
  grep -q "fake-w1" "$tmp/ascii.txt" || fail "no worker row"
  awk 'length($0) > 80 { exit 1 }' "$tmp/ascii.txt" || fail "a line is wider than 80 columns"
  [ "$(t display -p -t ascii '#{alternate_on}')" = 1 ] || fail "the dashboard is not on the alternate screen"
  [ "$(t display -p -t ascii '#{cursor_flag}')" = 0 ] || fail "the cursor is not hidden"
  end=$(( $(now_ms) + 5000 ))
  until t capture-pane -p -t utf8 >"$tmp/utf8.txt" && grep -q "█" "$tmp/utf8.txt"; do
    [ "$(now_ms)" -lt "$end" ] || { cat "$tmp/utf8.txt"; fail "no unicode bar in a UTF-8 locale"; }
    sleep 0.2
  done
  t send-keys -t ascii q
  t send-keys -t utf8 C-c
  for s in ascii utf8; do
    end=$(( $(now_ms) + 5000 ))
    until t capture-pane -p -t $s | grep -q "monitor-rc="; do
      [ "$(now_ms)" -lt "$end" ] || { t capture-pane -p -t $s; fail "$s: the monitor did not quit"; }
      sleep 0.1
    done
    t capture-pane -p -t $s | grep -q "monitor-rc=0" || { t capture-pane -p -t $s; fail "$s: non-zero exit status"; }
    [ "$(t display -p -t $s '#{alternate_on}')" = 0 ] || fail "$s: still on the alternate screen"
    [ "$(t display -p -t $s '#{cursor_flag}')" = 1 ] || fail "$s: cursor still hidden"
  done
  ;;

real_run)
  # A real flock-coordinator run with 2 spawned workers: --once --json shows its generation and both workers;
  # a --follow monitor started first sees every generation, the end, and both workers join and leave (none lost).
  "$COORD" --help 2>&1 | grep -q -- "--spawn-workers" || { echo "SKIP: flock-coordinator has no --spawn-workers yet"; exit 77; }
  d=156
  "$MON" --follow --domain $d >"$tmp/follow.log" 2>/dev/null &
  pids+=($!)
  sleep 0.5
  # Flights ten times longer than tiny's, so that the run lasts long enough for a snapshot mid-run.
  sed 's/"flocking_s": 40/"flocking_s": 400/' "$TINY" > "$tmp/slow.json"
  "$COORD" "$tmp/slow.json" --spawn-workers 2 --worker-exe "$WORKER" --domain $d --out "$tmp/run" >"$tmp/coord.log" 2>&1 &
  coord=$!
  pids+=($coord)
  end=$(( $(now_ms) + 60000 ))
  until "$MON" --once --json --domain $d --timeout 10 >"$tmp/out.json" 2>/dev/null &&
        jq -e '(.runs | length) == 1 and .runs[0].generation >= 1
               and ([.workers[] | select(.presence == "alive")] | length) == 2' "$tmp/out.json" >/dev/null; do
    [ "$(now_ms)" -lt "$end" ] || { cat "$tmp/out.json" "$tmp/coord.log" >&2; fail "never saw the run evolving with 2 workers"; }
    kill -0 $coord 2>/dev/null || { cat "$tmp/coord.log" >&2; fail "the run ended before a snapshot showed it evolving (too fast?)"; }
    sleep 0.2
  done
  cat "$tmp/out.json"; echo
  check "$tmp/out.json" '.runs[0] | .experiment_name == "tiny" and .generations_total == 8 and .flights_total > 0
                         and (.best_genetic_history | length) as $h | ($h == .generation or $h == .generation + 1)
                         and (.discriminator_held_out_accuracy | type == "number" and . >= 0 and . <= 1)'
  rc=0
  for _ in $(seq 1 900); do kill -0 $coord 2>/dev/null || break; sleep 0.1; done
  ! kill -0 $coord 2>/dev/null || fail "flock-coordinator still running after 90 s"
  wait $coord || rc=$?
  [ "$rc" = 0 ] || { cat "$tmp/coord.log" >&2; fail "flock-coordinator exited $rc"; }
  [ -s "$tmp/run/summary.json" ] || fail "the run wrote no summary.json"
  wait_for "run [^ ]+ finished after" "$tmp/follow.log" 10
  for _ in $(seq 1 50); do [ "$(grep -c ' left (' "$tmp/follow.log")" = 2 ] && break; sleep 0.1; done
  cat "$tmp/follow.log"
  grep -q 'initial population (generation 0)' "$tmp/follow.log" || fail "no generation 0 line"
  [ "$(grep -c 'finished generation [1-8]/8' "$tmp/follow.log")" = 8 ] || fail "want 8 generation lines"
  [ "$(grep -c ' joined (host' "$tmp/follow.log")" = 2 ] || fail "want 2 workers joined"
  [ "$(grep -c ' left (' "$tmp/follow.log")" = 2 ] || fail "want 2 workers left"
  ! grep -q ' lost (' "$tmp/follow.log" || fail "a spawned worker was reported lost"
  ;;

*) fail "unknown case $case_name" ;;
esac
echo "PASS ($case_name)"
