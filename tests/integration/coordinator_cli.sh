#!/usr/bin/env bash
# flock-coordinator's command line: bad experiment files and flags fail with
# exit 2 and a message naming the problem; --help documents every flag.
# Usage: coordinator_cli.sh FLOCK_COORDINATOR
set -euo pipefail
bin="$1"
work="$(mktemp -d /tmp/privflock-cli.XXXXXX)"
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

expect_error() {  # expect_error TEXT FILE-CONTENT
  printf '%s' "$2" > "$work/bad.json"
  set +e; "$bin" "$work/bad.json" --out "$work/run" > "$work/out" 2>&1; rc=$?; set -e
  [ "$rc" = 2 ] || fail "exit $rc for $2"
  grep -qF -- "$1" "$work/out" || fail "message lacks '$1': $(cat "$work/out")"
  [ ! -e "$work/run" ] || fail "a bad experiment created a run directory"
}
expect_error 'not valid JSON' '{"name": '
expect_error 'unknown key "ga.populaton"' '{"ga": {"populaton": 4}}'
expect_error 'flight.robots must be in [2, 1000], got 1' '{"flight": {"robots": 1}}'
expect_error 'ga.crossover must be one of' '{"ga": {"crossover": "double"}}'
expect_error 'discriminator.architecture must be one of "cnn", "set", got "rnn"' '{"discriminator": {"architecture": "rnn"}}'
expect_error 'discriminator.observation_order must be one of' '{"discriminator": {"observation_order": "random"}}'
expect_error 'discriminator.set_hidden must be in [1, 4096], got 0' '{"discriminator": {"architecture": "set", "set_hidden": 0}}'
# A GA setting the GA itself would refuse fails at load time, before the run directory exists.
expect_error 'ga.population must be even when crossover is "sbx", got 9' '{"ga": {"crossover": "sbx", "population": 9}}'

set +e; "$bin" /nonexistent.json > "$work/out" 2>&1; rc=$?; set -e
[ "$rc" != 0 ] || fail "missing file accepted"
set +e; "$bin" --bogus-flag x > "$work/out" 2>&1; rc=$?; set -e
[ "$rc" != 0 ] || fail "unknown flag accepted"

"$bin" --help > "$work/help"
for flag in --out --resume --local-threads --log-level; do
  grep -q -- "$flag" "$work/help" || fail "--help does not mention $flag"
done
echo "1 passed, 0 failed"
