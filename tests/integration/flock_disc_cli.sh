#!/usr/bin/env bash
# flock-disc end to end: collect windows from simulated flights, init, train,
# info and predict; the same collect with 1 and 2 threads gives identical
# files; bad files give clear errors with a non-zero exit.
# Usage: flock_disc_cli.sh FLOCK_DISC EXPERIMENT.json
set -euo pipefail
bin="$1"; exp="$2"
w="$(mktemp -d /tmp/privflock-disc.XXXXXX)"
trap 'rm -rf "$w"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$bin" collect --experiment "$exp" --flights 6 --hand-tuned --threads 2 --out-windows "$w/x.npy" --out-labels "$w/y.npy" \
  > "$w/collect.json" 2> "$w/collect.log" || fail "collect: $(tail -3 "$w/collect.log")"
"$bin" collect --experiment "$exp" --flights 6 --hand-tuned --threads 1 --out-windows "$w/x1.npy" --out-labels "$w/y1.npy" \
  > /dev/null 2>&1 || fail "collect (1 thread)"
cmp -s "$w/x.npy" "$w/x1.npy" && cmp -s "$w/y.npy" "$w/y1.npy" || fail "collect depends on the thread count"
windows=$(/usr/bin/python3 -c "import json,sys; print(json.load(open('$w/collect.json'))['windows'])")
[ "$windows" -gt 0 ] || fail "collect wrote no windows"

"$bin" train --windows "$w/x.npy" --labels "$w/y.npy" --epochs 3 --seed 4 --out "$w/a.bin" > "$w/train.log" 2>&1 \
  || fail "train: $(tail -3 "$w/train.log")"
"$bin" train --windows "$w/x.npy" --labels "$w/y.npy" --epochs 3 --seed 4 --out "$w/b.bin" > /dev/null 2>&1
cmp -s "$w/a.bin" "$w/b.bin" || fail "same seed, same data gave different weights"
grep -qi "accuracy" "$w/train.log" || fail "train printed no accuracy"

"$bin" info "$w/a.bin" > "$w/info.json"
grep -q "parameter" "$w/info.json" || fail "info: $(cat "$w/info.json")"
"$bin" predict "$w/a.bin" "$w/x.npy" > "$w/pred.json"
# Strict JSON: NaN / Infinity tokens (which Python's json would accept) are refused.
strict_json="import json,sys
def no(c): raise ValueError('not JSON: ' + c)
d = json.load(open(sys.argv[1]), parse_constant=no)"
n=$(/usr/bin/python3 -c "$strict_json
d=d.get('logits', d); print(len(d))" "$w/pred.json")
[ "$n" = "$windows" ] || fail "predict gave $n rows for $windows windows"

# The set network: trained reproducibly, its file says so, predict reads the
# architecture from the file; a --weights file of another architecture is a bad command line.
"$bin" train --architecture set --shuffle-robots --windows "$w/x.npy" --labels "$w/y.npy" --epochs 2 --seed 4 \
  --out "$w/s.bin" > "$w/train_set.log" 2>&1 || fail "train set: $(tail -3 "$w/train_set.log")"
"$bin" train --architecture set --shuffle-robots --windows "$w/x.npy" --labels "$w/y.npy" --epochs 2 --seed 4 \
  --out "$w/s2.bin" > /dev/null 2>&1
cmp -s "$w/s.bin" "$w/s2.bin" || fail "set network: same seed, same data gave different weights"
"$bin" info "$w/s.bin" | grep -q '"architecture": "set"' || fail "info does not name the set architecture"
"$bin" info "$w/a.bin" | grep -q '"architecture": "cnn"' || fail "info does not name the cnn architecture"
"$bin" predict "$w/s.bin" "$w/x.npy" > "$w/pred_set.json" || fail "predict with set weights"
"$bin" train --weights "$w/s.bin" --windows "$w/x.npy" --labels "$w/y.npy" --epochs 1 --out "$w/s3.bin" > /dev/null 2>&1 \
  || fail "continue training set weights"
set +e; "$bin" train --weights "$w/s.bin" --architecture cnn --windows "$w/x.npy" --labels "$w/y.npy" --epochs 1 \
  --out "$w/bad.bin" > "$w/err" 2>&1; rc=$?; set -e
[ "$rc" -eq 2 ] && grep -q "architecture" "$w/err" || fail "architecture mismatch: exit $rc, $(cat "$w/err")"
"$bin" init --robots 9 --samples 11 --architecture set --out "$w/i.bin" | grep -q '"parameters":16769' \
  || fail "init --architecture set"

# Damaged inputs: clear error, non-zero exit, no crash (exit codes >= 128 are signals).
head -c 100 "$w/a.bin" > "$w/trunc.bin"
set +e; "$bin" info "$w/trunc.bin" > "$w/err" 2>&1; rc=$?; set -e
[ "$rc" -ne 0 ] && [ "$rc" -lt 128 ] || fail "truncated weights: exit $rc"
grep -q "trunc.bin" "$w/err" || fail "error does not name the file: $(cat "$w/err")"
set +e; "$bin" predict "$w/a.bin" "$w/y.npy" > "$w/err" 2>&1; rc=$?; set -e
[ "$rc" -ne 0 ] && [ "$rc" -lt 128 ] || fail "labels given as windows: exit $rc"
# Non-finite inputs (issue 17): refused with a clear error, never trained on or written.
expect_exit() {  # expect_exit CODE PATTERN ARGS...: flock-disc ARGS exits CODE, stderr matches PATTERN
  local want="$1" pattern="$2"; shift 2
  set +e; "$bin" "$@" > "$w/out" 2> "$w/err"; local rc=$?; set -e
  [ "$rc" = "$want" ] || fail "flock-disc $*: exit $rc, expected $want: $(cat "$w/err")"
  grep -q -- "$pattern" "$w/err" || fail "flock-disc $*: stderr lacks '$pattern': $(cat "$w/err")"
}
/usr/bin/python3 -c "
import numpy as np, sys
x = np.load(sys.argv[1]); x.reshape(-1)[40] = np.nan; np.save(sys.argv[2], x)" "$w/x.npy" "$w/xnan.npy"
expect_exit 1 "xnan.npy: value 40 (window 0, sample 1, robot 4, axis 1) is nan; windows must be finite" \
  train --windows "$w/xnan.npy" --labels "$w/y.npy" --epochs 1 --out "$w/nan.bin"
[ ! -e "$w/nan.bin" ] || fail "train wrote weights from non-finite windows"
expect_exit 1 "xnan.npy: value 40" predict "$w/a.bin" "$w/xnan.npy"
for flag in "--lr nan" "--lr inf" "--lr 1e30" "--lr 0" "--grad-clip nan" "--grad-clip -inf" "--momentum nan" \
            "--weight-decay inf" "--dropout nan"; do
  # shellcheck disable=SC2086
  expect_exit 2 "is not a finite number in" train --windows "$w/x.npy" --labels "$w/y.npy" --epochs 1 $flag \
    --out "$w/flag.bin"
done
[ ! -e "$w/flag.bin" ] || fail "train wrote weights despite a bad flag"
# A weights file with a NaN parameter (the last value of fc2.bias, CRC fixed up) is refused naming the tensor.
/usr/bin/python3 -c "
import struct, sys, zlib
b = bytearray(open(sys.argv[1], 'rb').read())
b[-8:-4] = struct.pack('<f', float('nan'))
b[-4:] = struct.pack('<I', zlib.crc32(bytes(b[:-4])))
open(sys.argv[2], 'wb').write(b)" "$w/a.bin" "$w/wnan.bin"
expect_exit 1 "wnan.bin: tensor 'fc2.bias' holds nan at index" info "$w/wnan.bin"
expect_exit 1 "wnan.bin: tensor 'fc2.bias' holds nan" predict "$w/wnan.bin" "$w/x.npy"
expect_exit 1 "wnan.bin: tensor 'fc2.bias' holds nan" train --weights "$w/wnan.bin" --windows "$w/x.npy" \
  --labels "$w/y.npy" --epochs 1 --out "$w/c.bin"
# An experiment file with a number beyond a double's range is a ConfigError (exit 2) naming file and key.
printf '{"flight": {"flocking_s": 1e309}}' > "$w/overflow.json"
expect_exit 2 "overflow.json: number 1e309 at flight.flocking_s is outside the range of a double" \
  collect --experiment "$w/overflow.json" --flights 1 --out-windows "$w/o.npy" --out-labels "$w/o_y.npy"
echo "1 passed, 0 failed"
