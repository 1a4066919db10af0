#!/usr/bin/env bash
# The paper-sized run (100 hand-tuned pretraining flights, 150 epochs, then 50
# generations of 10 flights of 9 robots, 186 s flights) on this machine, for
# each trajectory class given (default: sine), with --local-threads 2. Prints
# wall time, the share spent in flights / training / bookkeeping, the
# pretraining held-out accuracy (paper: 86.9%), and the first generation at
# which the champion's F <= kappa (paper: within 10 generations).
# Usage: tests/bench/paper_run.sh BUILD [line|sine|chevron ...]
set -euo pipefail
build="${1:-build}"; shift || true
classes=("$@"); [ ${#classes[@]} -gt 0 ] || classes=(sine)
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
out="$(mktemp -d /tmp/privflock-paper.XXXXXX)"
for c in "${classes[@]}"; do
  start=$(date +%s.%N)
  "$build/coordinator/flock-coordinator" "$here/deploy/experiments/$c.json" --out "$out/$c" --local-threads 2 \
      > "$out/$c.log" 2>&1
  end=$(date +%s.%N)
  /usr/bin/python3 - "$out/$c" "$start" "$end" "$c" <<'PY'
import json, sys
d, start, end, c = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
wall = end - start
t = [json.loads(l) for l in open(d + "/timings.jsonl")]
flights = sum(x.get("flights_s", 0) for x in t)
training = sum(x.get("training_s", 0) for x in t)
scoring = sum(x.get("scoring_s", 0) for x in t)
pre = json.load(open(d + "/pretrain.json"))
exp = json.load(open(d + "/experiment.json"))
kappa = exp["objective"]["kappa"]
first = None
for l in open(d + "/generations.jsonl"):
    g = json.loads(l)
    f = g["champions"]["min_F"]
    if f and f["F"] is not None and f["F"] <= kappa:
        first = g["generation"]; break
s = json.load(open(d + "/summary.json"))
print(f"{c}: wall {wall:.1f} s; flights {flights:.1f} s ({100*flights/wall:.0f}%), "
      f"training {training:.1f} s ({100*training/wall:.0f}%), scoring {scoring:.2f} s, "
      f"bookkeeping {wall-flights-training-scoring:.1f} s ({100*(wall-flights-training-scoring)/wall:.0f}%)")
print(f"{c}: pretraining held-out accuracy {100*pre['test_accuracy']:.1f}% (train {100*pre['train_accuracy']:.1f}%), "
      f"flights {s['flights_done']} ({s['flights_failed']} failed)")
print(f"{c}: champion F <= kappa ({kappa}) first at generation {first}; final min F {s['champion_min_F']['F']:.4f}, "
      f"min Y {s['champion_min_Y']['Y']:.4f}")
PY
done
echo "run directories in $out"
