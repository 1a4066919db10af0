#!/usr/bin/env bash
# `make demo`: one flight of each trajectory class with the hand-tuned
# controller on the quick experiment, printing each flight's metrics and F.
set -euo pipefail
build="${1:-build}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
sim="$build/tools/flock-sim"
[ -x "$sim" ] || { echo "demo: $sim not built (run make build)" >&2; exit 1; }
out="${PRIVFLOCK_DEMO_OUT:-$here/runs/demo}"
mkdir -p "$out"
for traj in line sine chevron; do
  echo "== $traj: one hand-tuned 9-robot flight (deploy/experiments/quick.json)"
  "$sim" --experiment "$here/deploy/experiments/quick.json" --hand-tuned --trajectory "$traj" \
         --seed 1 --csv "$out/$traj.csv" | tee "$out/$traj.json"
done
echo "demo: trajectories and metrics written to $out"
