#!/usr/bin/env bash
# Runs every libFuzzer target of a `make fuzz` build for a bounded time over
# its committed seed corpus (tests/fuzz/corpus/<target>, read only) and a
# working corpus in the build folder (new inputs go there). Fails on any
# crash, leak, sanitizer report or timeout; the input is kept as
# BUILD/fuzz-artifacts/<target>/crash-* (or leak-*, timeout-*, oom-*).
#
#   tests/fuzz/run-fuzzers.sh BUILD_DIR [SECONDS_PER_TARGET] [TARGET...]
set -euo pipefail
build="$1"; seconds="${2:-30}"; shift $(( $# >= 2 ? 2 : 1 ))
src="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for d in "$src"/corpus/*/; do targets+=("$(basename "$d")"); done
fi
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
failed=()
for t in "${targets[@]}"; do
  bin="$build/tests/fuzz/fuzz_$t"
  [ -x "$bin" ] || { echo "run-fuzzers: no $bin (build it with make fuzz)" >&2; exit 2; }
  work="$build/fuzz-corpus/$t"; art="$build/fuzz-artifacts/$t"
  mkdir -p "$work" "$art"
  echo "run-fuzzers: $t for $seconds s"
  # -timeout: one input taking over 10 s is a hang; -rss_limit_mb: an input needing over 2 GB is a bug.
  if ! "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
       -artifact_prefix="$art/" "$work" "$src/corpus/$t" > "$build/fuzz-$t.log" 2>&1; then
    echo "run-fuzzers: $t FAILED; see $build/fuzz-$t.log and $art/" >&2
    tail -40 "$build/fuzz-$t.log" >&2
    failed+=("$t")
  fi
  grep -E "^stat::number_of_executed_units|^stat::peak_rss_mb" "$build/fuzz-$t.log" | sed "s/^/  $t /" || true
done
if [ ${#failed[@]} -ne 0 ]; then echo "run-fuzzers: failed: ${failed[*]}" >&2; exit 1; fi
echo "run-fuzzers: ${#targets[@]} targets, $seconds s each, no findings"
