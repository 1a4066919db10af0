#!/usr/bin/env bash
# `make reproduce`: the paper-size line, sine and chevron runs, flock-eval on
# their champions (index and shuffled order) and the generalisation matrix
# (σ² 0, 0.25, 1, 4), flock-plot's figures (with the SM2 and SM3 figures from
# flock-eval's reports) and REPORT.md (tools/flock-report), all in OUT;
# the elapsed time of each stage is printed and kept in OUT/timings.txt.
#
# The coordinators create DDS participants: run this inside tests/netns-run.sh
# (make reproduce does).
#
# Usage: tools/reproduce/reproduce.sh BUILD OUT
# Environment:
#   WORKERS=1     flights on a pool of local flock-worker processes over DDS
#                 (POOL of them, one slot each) shared by the three coordinators;
#                 otherwise in-process, the three runs side by side on the cores
#   POOL=N        workers in the pool (default: one per core)
#   FLIGHTS=K     flock-eval's fresh flights per controller (default 30)
#   JOBS=N        cores to use (default: nproc)
#   EXPERIMENTS=D the folder of line.json, sine.json, chevron.json (default deploy/experiments)
#   REPRO_COMMAND the command recorded in OUT/meta/command.txt
set -euo pipefail
build="${1:?usage: reproduce.sh BUILD OUT}"
out="${2:?usage: reproduce.sh BUILD OUT}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
jobs="${JOBS:-$(nproc)}"
flights="${FLIGHTS:-30}"
noise="0,0.25,1,4"
classes=(line sine chevron)
experiments="${EXPERIMENTS:-$here/deploy/experiments}"
coordinator="$build/coordinator/flock-coordinator"
eval_bin="$build/tools/flock-eval"
worker_bin="$build/worker/flock-worker"

for exe in "$coordinator" "$eval_bin" "$worker_bin"; do
  [ -x "$exe" ] || { echo "reproduce: $exe not built (run make build)" >&2; exit 1; }
done
if [ -e "$out" ]; then
  echo "reproduce: $out already exists; give another OUT=" >&2; exit 2
fi
mkdir -p "$out"/{runs,eval,meta,logs,figures}
out="$(cd "$out" && pwd)"

worker_pids=()
stop_workers() {
  local pid
  for pid in "${worker_pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${worker_pids[@]}"; do wait "$pid" 2>/dev/null || true; done
  worker_pids=()
}
trap stop_workers EXIT

total_start=$(date +%s.%N)
stage_start=$total_start
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN { print b - a }'; }
stage() {  # NAME: prints and records the time since the previous stage
  local now; now=$(date +%s.%N)
  local line; line=$(printf "reproduce: %-28s %6.1f s" "$1" "$(elapsed "$stage_start" "$now")")
  echo "$line"; echo "$line" >> "$out/timings.txt"
  stage_start=$now
}

capture_meta() {
  local describe hash
  describe="$(git -C "$here" describe --always --dirty --abbrev=12 2>/dev/null || echo unknown)"
  hash="$(git -C "$here" rev-parse HEAD 2>/dev/null || echo unknown)"
  echo "$describe ($hash)" > "$out/meta/commit.txt"
  echo "${REPRO_COMMAND:-tools/reproduce/reproduce.sh $build OUT}" > "$out/meta/command.txt"
}

start_pool() {
  local n="${POOL:-$jobs}" i
  for i in $(seq 1 "$n"); do
    "$worker_bin" --slots 1 --name "reproduce-$i" > "$out/logs/worker-$i.log" 2>&1 &
    worker_pids+=($!)
  done
  echo "reproduce: $n flock-worker processes (one slot each) serve the three runs over DDS"
  where=(--workers --min-workers "$n")
}

run_all() {
  local c pid status=0 threads=$(( (jobs + 2) / 3 ))
  local -a pids=()
  where=(--local-threads "$threads")
  [ "${WORKERS:-0}" = 1 ] && start_pool
  for c in "${classes[@]}"; do
    "$coordinator" "$experiments/$c.json" --out "$out/runs/$c" "${where[@]}" \
      > "$out/logs/run-$c.log" 2>&1 &
    pids+=($!)
  done
  for pid in "${pids[@]}"; do wait "$pid" || status=1; done
  stop_workers
  if [ "$status" != 0 ]; then
    echo "reproduce: a run failed; see $out/logs/run-*.log" >&2; tail -3 "$out"/logs/run-*.log >&2; exit 1
  fi
}

evaluate() {  # the champions of each run in both orders, then the matrix in both orders
  local c order
  for c in "${classes[@]}"; do
    for order in index shuffled; do
      "$eval_bin" champions "$out/runs/$c" --flights "$flights" --order "$order" --noise "$noise" \
        --threads "$jobs" --out "$out/eval/champions-$c-$order.json" \
        --markdown "$out/eval/champions-$c-$order.md" 2>> "$out/logs/eval.log"
    done
  done
  stage "flock-eval champions (6)"
  for order in index shuffled; do
    "$eval_bin" matrix "$out/runs/line" "$out/runs/sine" "$out/runs/chevron" --flights "$flights" \
      --order "$order" --noise "$noise" --threads "$jobs" --out "$out/eval/matrix-$order.json" \
      --markdown "$out/eval/matrix-$order.md" 2>> "$out/logs/eval.log"
  done
  stage "flock-eval matrix (2)"
}

plot() {
  local -a evals=()
  local f
  for f in "$out"/eval/*.json; do evals+=(--eval "$f"); done
  /usr/bin/python3 "$here/tools/flock-plot" "$out/runs/line" "$out/runs/sine" "$out/runs/chevron" \
    "${evals[@]}" --out "$out/figures" --dpi 150 > "$out/logs/plot.log" 2>&1 \
    || { echo "reproduce: flock-plot failed:" >&2; tail -5 "$out/logs/plot.log" >&2; exit 1; }
}

capture_meta
echo "reproduce: into $out ($jobs cores, $( [ "${WORKERS:-0}" = 1 ] && echo "worker pool" || echo "in-process"))"
run_all
stage "runs (line, sine, chevron)"
evaluate
plot
stage "flock-plot"
/usr/bin/python3 "$here/tools/flock-report" "$out" > /dev/null
stage "REPORT.md"
printf "reproduce: %-28s %6.1f s\n" "total" "$(elapsed "$total_start" "$(date +%s.%N)")" | tee -a "$out/timings.txt"
echo "reproduce: the report is $out/REPORT.md"
