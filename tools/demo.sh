#!/usr/bin/env bash
# `make demo`: a small co-optimisation on this machine (deploy/experiments/quick.json:
# 300 pretraining flights, then 10 generations of 10 flights of 9 robots), printing
# where its run directory is and its champions' scores, then drawing its figures
# (tools/flock-plot). Flights run on local flock-worker processes over DDS
# (loopback only), as on a cluster.
set -euo pipefail
build="${1:-build}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
coordinator="$build/coordinator/flock-coordinator"
[ -x "$coordinator" ] || { echo "demo: $coordinator not built (run make build)" >&2; exit 1; }
out="${PRIVFLOCK_DEMO_OUT:-$here/runs/demo-$(date +%Y%m%d-%H%M%S)}"
echo "demo: co-optimising on deploy/experiments/quick.json into $out"
"$coordinator" "$here/deploy/experiments/quick.json" --out "$out" --spawn-workers "${PRIVFLOCK_DEMO_WORKERS:-2}"
echo "demo: per-generation records in $out/generations.jsonl, champion trajectories in $out/champions/"
echo "demo: drawing the run's figures (tools/flock-plot)"
/usr/bin/python3 "$here/tools/flock-plot" "$out" --out "$out/figures"
echo "demo: figures (PNG and SVG, each with a CSV of its numbers) in $out/figures/"
