#!/usr/bin/env bash
# Runs every Google Benchmark binary under BUILD/tests/bench and prints its table.
set -euo pipefail
build="${1:-build}"
shopt -s nullglob
ran=0
for b in "$build"/tests/bench/bench_*; do
  [ -x "$b" ] || continue
  echo "== $(basename "$b")"
  "$b" --benchmark_counters_tabular=true
  ran=$((ran + 1))
done
[ "$ran" -gt 0 ] || { echo "no benchmark binaries under $build/tests/bench" >&2; exit 1; }
