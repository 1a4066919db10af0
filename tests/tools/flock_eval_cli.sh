#!/usr/bin/env bash
# flock-eval from the command line on a small run directory made here (a
# tiny experiment, fresh weights from flock-disc init, hand-written
# champions): champions and matrix reports byte-identical on 1 and 2
# threads, Markdown tables, and every bad input exits 2 naming the problem.
# Usage: flock_eval_cli.sh FLOCK_EVAL FLOCK_DISC
set -euo pipefail
bin="$1"; disc="$2"
w="$(mktemp -d /tmp/privflock-eval.XXXXXX)"
trap 'rm -rf "$w"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

genes='[1.5, 0.2, -0.3, 1.0, 0.5, 0.5, 1.0, 3.0, 10.0, 10.0, 1.0, 1.0, 1.0, 3.0, 10.0, 10.0]'
make_run() {  # DIR TRAJECTORY ROBOTS
  mkdir -p "$1"
  printf '{"name": "eval-cli", "seed": 4, "flight": {"robots": %s, "trajectory": "%s", "flocking_s": 40, "settle_s": 10},
    "pretrain": {"flights": 0, "epochs": 2}}\n' "$3" "$2" > "$1/experiment.json"
  printf '{"champion_min_F": {"genes": %s, "F": 0.5}, "champion_min_Y": {"genes": %s, "F": 0.6}, "best": {"genes": %s}}\n' \
    "$genes" "$genes" "$genes" > "$1/summary.json"
  "$disc" init --robots "$3" --samples 11 --seed 1 --out "$1/discriminator.bin" > /dev/null
  "$disc" init --robots "$3" --samples 11 --seed 2 --out "$1/pretrained.bin" > /dev/null
}
make_run "$w/line" line 5
make_run "$w/sine" sine 5

# Same report on 1 and 2 threads (shuffled order, two noise levels).
for t in 1 2; do
  "$bin" champions "$w/line" --flights 3 --threads $t --order shuffled --noise 0,1 --epochs 1 \
    --out "$w/c$t.json" --markdown "$w/c$t.md" 2> "$w/c$t.log" || fail "champions ($t threads): $(tail -3 "$w/c$t.log")"
done
cmp -s "$w/c1.json" "$w/c2.json" || fail "champions report depends on the thread count"
grep -q '| min_Y |' "$w/c1.md" || fail "champions Markdown: $(cat "$w/c1.md")"
grep -q 'flights' "$w/c1.log" || fail "no progress on stderr"
for t in 1 2; do
  "$bin" matrix "$w/line" "$w/sine" --flights 2 --threads $t --noise 0,0.25 --out "$w/m$t.json" > "$w/m$t.md" 2> "$w/m$t.log" \
    || fail "matrix ($t threads): $(tail -3 "$w/m$t.log")"
done
cmp -s "$w/m1.json" "$w/m2.json" || fail "matrix report depends on the thread count"
grep -q '| D_pre |' "$w/m1.md" && grep -q 'sine min-Υ' "$w/m1.md" || fail "matrix Markdown on stdout: $(cat "$w/m1.md")"

# Bad input: exit 2 and a message naming the problem.
expect_2() {  # WHAT PATTERN ARGS...
  local what="$1" pattern="$2"; shift 2
  set +e; "$bin" "$@" > "$w/out" 2> "$w/err"; local rc=$?; set -e
  [ "$rc" -eq 2 ] || fail "$what: exit $rc, expected 2 ($(cat "$w/err"))"
  grep -q -- "$pattern" "$w/err" || fail "$what: message does not name $pattern: $(cat "$w/err")"
}
expect_2 "K < 2" "--flights" champions "$w/line" --flights 1
expect_2 "negative σ²" "--noise" champions "$w/line" --noise 0,-0.5
expect_2 "σ² not a number" "--noise" champions "$w/line" --noise 0,x
expect_2 "unknown order" "--order" champions "$w/line" --order sideways
expect_2 "unknown architecture" "--architecture" champions "$w/line" --architecture rnn
expect_2 "bad seed" "--seed" champions "$w/line" --seed -3
expect_2 "no run directory" "no such directory" champions "$w/none"
mkdir -p "$w/other" && cp -r "$w/line/." "$w/other/"
"$disc" init --robots 4 --samples 11 --seed 1 --out "$w/other/discriminator.bin" > /dev/null
expect_2 "weights of another N" "flight.robots = 5" champions "$w/other"
"$disc" init --robots 5 --samples 9 --seed 1 --out "$w/other/discriminator.bin" > /dev/null
expect_2 "weights of another C" "window samples = 11" champions "$w/other"
expect_2 "matrix: weights of another C" "discriminator.bin" matrix "$w/line" "$w/other"
rm "$w/other/discriminator.bin"
expect_2 "no discriminator" "discriminator.bin: missing" champions "$w/other"
rm "$w/other/summary.json"
expect_2 "no champions" "no champions" champions "$w/other"
rm "$w/other/experiment.json"
expect_2 "no experiment" "experiment.json" champions "$w/other"
# A run of the set network: its weights files load as the experiment says,
# and the retrained adversary is the set network by default or a cnn on request.
mkdir -p "$w/set" && cp "$w/line/experiment.json" "$w/line/summary.json" "$w/set/"
sed -i 's/"pretrain"/"discriminator": {"architecture": "set", "observation_order": "shuffled"}, "pretrain"/' "$w/set/experiment.json"
"$disc" init --architecture set --robots 5 --samples 11 --seed 1 --out "$w/set/discriminator.bin" > /dev/null
"$disc" init --architecture set --robots 5 --samples 11 --seed 2 --out "$w/set/pretrained.bin" > /dev/null
"$bin" champions "$w/set" --flights 3 --threads 2 --order shuffled --epochs 1 --out "$w/set.json" --markdown "$w/set.md" \
  2> "$w/set.log" || fail "champions of a set run: $(tail -3 "$w/set.log")"
grep -q '"architecture": "set"' "$w/set.json" || fail "set run: retrained adversary is not the set network"
grep -q 'the set network, trained in shuffled order' "$w/set.md" || fail "set run Markdown: $(head -3 "$w/set.md")"
"$bin" champions "$w/set" --flights 3 --threads 2 --epochs 1 --architecture cnn --out "$w/setc.json" > /dev/null 2>&1 \
  || fail "champions of a set run, retrained cnn"
grep -q '"architecture": "cnn"' "$w/setc.json" || fail "--architecture cnn not in the report"
mkdir -p "$w/set-cnn" && cp -r "$w/set/." "$w/set-cnn/"
"$disc" init --robots 5 --samples 11 --seed 1 --out "$w/set-cnn/discriminator.bin" > /dev/null
expect_2 "cnn weights in a set run" "discriminator.architecture = set" champions "$w/set-cnn"
"$bin" --help | grep -q champions || fail "--help does not list champions"
"$bin" champions --help | grep -q -- "--order" || fail "champions --help does not explain --order"
"$bin" champions --help | grep -q -- "--architecture" || fail "champions --help does not explain --architecture"
echo "1 passed, 0 failed"
