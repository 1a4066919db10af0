#!/usr/bin/env bash
# DDS Security end to end (issue 14), with a PKI made here by
# deploy/security/make-pki.sh (no key is ever committed):
# - a secure run on 2 secure workers is byte-identical to the plain run, also
#   with --spawn-workers --worker-security;
# - while it runs, an unauthenticated intruder (flock-security-probe, plain DDS)
#   reads every topic and publishes on every topic: it sees 0 samples, matches
#   no one, and a plain flock-monitor sees nothing;
# - a participant with a valid worker certificate cannot publish tasks or
#   progress, one with a monitor certificate cannot publish anything (their
#   writers are refused), one with a valid worker certificate but permissions
#   from a permissions CA of its own (past privflock's checks, through a
#   profile) sees nothing and reaches no one, and the secure flock-monitor
#   shows no forged worker or run; the run's outputs are unchanged meanwhile;
# - an expired certificate, a certificate from another identity CA, permissions
#   signed by the identity CA, a missing key and security with a Discovery
#   Server are refused: exit 2, the message names the file (or the server);
# - a rotated worker certificate still joins; a revoked worker (its old folder)
#   is shut out once the others have the re-signed files.
# Usage: security.sh FLOCK_COORDINATOR FLOCK_WORKER FLOCK_MONITOR FLOCK_SECURITY_PROBE EXPERIMENT.json DOMAIN SOURCE_DIR
# Runs inside a private network namespace (re-execs through tests/netns-run.sh when not in one yet).
set -euo pipefail
coord=$1 worker=$2 mon=$3 probe=$4 exp=$5 d=$6 src=$7
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [ "${PRIVFLOCK_IN_NETNS:-}" != 1 ] && [ -z "${FASTRTPS_DEFAULT_PROFILES_FILE:-}" ]; then
  exec "$here/../netns-run.sh" "$0" "$@"
fi
command -v openssl >/dev/null || { echo "SKIP: openssl is not installed"; exit 77; }
command -v jq >/dev/null || { echo "SKIP: jq is not installed"; exit 77; }
w="$(mktemp -d /tmp/privflock-security.XXXXXX)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  fastdds shm clean >/dev/null 2>&1 || true
  rm -rf "$w"
}
trap cleanup EXIT
[ -n "${SECURITY_KEEP:-}" ] && trap - EXIT  # SECURITY_KEEP=1: leave $w (and processes) for a look
fail() { echo "FAIL: $*" >&2; for f in "$w"/*.log; do echo "== $f"; tail -n 8 "$f"; done >&2; exit 1; }
wait_for() {  # wait_for PATTERN FILE SECONDS
  local end=$(( $(date +%s) + $3 ))
  while [ "$(date +%s)" -le "$end" ]; do
    grep -qE "$1" "$2" 2>/dev/null && return 0
    sleep 0.05
  done
  fail "'$1' did not appear in $2 within $3 s"
}
same() {  # same DIR: outputs equal the plain run's
  for f in generations.jsonl discriminator.bin pretrain.json summary.json champions/min_F.csv champions/min_Y.csv; do
    cmp -s "$w/plain/$f" "$1/$f" || fail "$f of $1 differs from the plain run"
  done
}
expect_line() {  # expect_line FILE LINE
  grep -qxF "$2" "$1" || { cat "$1" >&2; fail "$1 lacks the line '$2'"; }
}
start_worker() {  # start_worker NAME FOLDER
  "$worker" --slots 1 --domain "$d" --name "$1" --lease 2 --security "$2" > "$w/$1.log" 2>&1 &
  pids+=($!)
}
stop_all() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  pids=()
}

pki="$w/pki"
"$src/deploy/security/make-pki.sh" "$pki" --coordinators 1 --workers 3 --monitors 1 > "$w/pki.log" 2>&1 || fail "make-pki.sh"
n="$pki/nodes"
[ "$(stat -c %a "$n/worker-1/key.pem")" = 600 ] || fail "key.pem is not mode 0600"
# Idempotent: a second run keeps every certificate.
sum1="$(cat "$pki"/ca/*.pem "$n"/*/cert.pem | sha256sum)"
"$src/deploy/security/make-pki.sh" "$pki" --coordinators 1 --workers 3 --monitors 1 > "$w/pki2.log" 2>&1 || fail "make-pki.sh again"
[ "$sum1" = "$(cat "$pki"/ca/*.pem "$n"/*/cert.pem | sha256sum)" ] || fail "a second make-pki.sh changed a certificate"
"$src/deploy/security/make-pki.sh" "$w/dp" --coordinators 0 --workers 1 --data-protection NONE > "$w/dp.log" 2>&1 ||
  fail "make-pki.sh --data-protection NONE"
grep -q "<data_protection_kind>NONE</data_protection_kind>" "$w/dp/governance.xml" || fail "--data-protection NONE not in the governance"
grep -q "<rtps_protection_kind>ENCRYPT</rtps_protection_kind>" "$w/dp/governance.xml" || fail "--data-protection NONE turned RTPS encryption off"
rc=0; "$src/deploy/security/make-pki.sh" "$w/dp" --data-protection OFF > /dev/null 2>&1 || rc=$?
[ "$rc" = 2 ] || fail "make-pki.sh --data-protection OFF exited $rc, not 2"
echo "ok: make-pki.sh (idempotent, keys 0600, --data-protection)"

# A forger: worker-3's valid certificate and key, with permissions that grant it everything, signed
# by a permissions CA of its own making (its governance too), so that its own Fast DDS accepts them;
# it goes past privflock's checks through a profile that sets the dds.sec.* properties. Only the
# other participants' access control can stop it.
cp -r "$n/worker-3" "$w/forger"
sed -e 's|<publish>.*</publish>||; s|<subscribe>.*</subscribe>|<publish><topics><topic>*</topic></topics></publish><subscribe><topics><topic>*</topic></topics></subscribe>|' \
  "$n/worker-3/permissions.xml" > "$w/forger/permissions.xml"
grep -q '<topic>\*</topic>' "$w/forger/permissions.xml" || fail "could not write the forger's permissions"
openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 -out "$w/forger-ca.key" 2> /dev/null
openssl req -x509 -new -sha256 -key "$w/forger-ca.key" -days 30 -subj "/O=privflock/CN=privflock permissions CA" \
  -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" \
  -out "$w/forger/permissions_ca.pem"
for doc in permissions governance; do
  src_xml="$w/forger/permissions.xml"; [ "$doc" = governance ] && src_xml="$pki/governance.xml"
  openssl smime -sign -text -in "$src_xml" -out "$w/forger/$doc.p7s" -signer "$w/forger/permissions_ca.pem" \
    -inkey "$w/forger-ca.key"
done
prop() { echo "<property><name>dds.sec.$1</name><value>$2</value></property>"; }
props="<propertiesPolicy><properties>$(prop auth.plugin builtin.PKI-DH)$(prop access.plugin builtin.Access-Permissions)"
props+="$(prop crypto.plugin builtin.AES-GCM-GMAC)"
props+="$(prop auth.builtin.PKI-DH.identity_ca "file://$w/forger/identity_ca.pem")"
props+="$(prop auth.builtin.PKI-DH.identity_certificate "file://$w/forger/cert.pem")"
props+="$(prop auth.builtin.PKI-DH.private_key "file://$w/forger/key.pem")"
props+="$(prop access.builtin.Access-Permissions.permissions_ca "file://$w/forger/permissions_ca.pem")"
props+="$(prop access.builtin.Access-Permissions.governance "file://$w/forger/governance.p7s")"
props+="$(prop access.builtin.Access-Permissions.permissions "file://$w/forger/permissions.p7s")</properties></propertiesPolicy>"
awk -v p="$props" '{ print } /<rtps>/ && !done { print p; done = 1 }' "$src/deploy/fastdds/loopback.xml" > "$w/forger.xml"

# The plain run, the reference.
"$coord" "$exp" --out "$w/plain" --spawn-workers 2 --domain "$d" > "$w/plain.log" 2>&1 || fail "plain run"

# The secure run, with intruders on the same domain throughout.
start_worker worker-1 "$n/worker-1"
start_worker worker-2 "$n/worker-2"
wait_for "joined DDS domain" "$w/worker-1.log" 20
wait_for "joined DDS domain" "$w/worker-2.log" 20
"$probe" --domain "$d" --publish tasks,results,workers,progress --duration 30 > "$w/rogue.out" 2> "$w/rogue.log" &
rogue=$!; pids+=($rogue)
"$probe" --domain "$d" --security "$n/worker-3" --publish tasks,progress --duration 30 > "$w/as-worker.out" 2> "$w/as-worker.log" &
as_worker=$!; pids+=($as_worker)
"$probe" --domain "$d" --security "$n/monitor-1" --publish tasks,results,workers,progress --duration 30 \
  > "$w/as-monitor.out" 2> "$w/as-monitor.log" &
as_monitor=$!; pids+=($as_monitor)
"$probe" --domain "$d" --profile "$w/forger.xml" --publish tasks,progress,results,workers --duration 30 \
  > "$w/forger.out" 2> "$w/forger.log" &
forger=$!; pids+=($forger)
sleep 3
# A secure monitor sees the two workers and nothing forged; a plain one sees nothing at all.
# --settle 3: each secure participant's handshake takes its own round trips, and
# under load 1 s without news came before worker-2's (the monitor saw worker-1 only).
"$mon" --once --json --domain "$d" --security "$n/monitor-1" --timeout 10 --settle 3 > "$w/monitor.json" 2> "$w/monitor.log" ||
  fail "secure flock-monitor --once"
[ "$(jq -r '[.workers[].worker_id] | sort | join(" ")' "$w/monitor.json")" = "worker-1 worker-2" ] ||
  { cat "$w/monitor.json" >&2; fail "the secure monitor saw other workers than worker-1 worker-2"; }
[ "$(jq '.runs | length' "$w/monitor.json")" = 0 ] || { cat "$w/monitor.json" >&2; fail "the secure monitor saw a (forged) run"; }
echo "ok: a secure monitor sees worker-1 worker-2 and nothing forged"

"$coord" "$exp" --out "$w/secure" --workers --min-workers 2 --domain "$d" --security "$n/coordinator-1" \
  > "$w/secure.log" 2>&1 &
cpid=$!; pids+=($cpid)
wait "$cpid" || fail "secure run"
same "$w/secure"
grep -q "forged" "$w/secure/flights.jsonl" && fail "a forged sample reached the run's flights.jsonl"
echo "ok: the secure run (2 workers, intruders trying) is byte-identical to the plain run"

wait "$as_monitor" || fail "probe with the monitor certificate failed"
wait "$as_worker" || fail "probe with a worker certificate failed"
wait "$rogue" || fail "unauthenticated probe failed"
for t in tasks results workers progress; do
  expect_line "$w/rogue.out" "read $t: samples 0, writers matched 0"
  grep -qE "^write $t: written [1-9][0-9]*, readers matched 0$" "$w/rogue.out" ||
    { cat "$w/rogue.out" >&2; fail "the unauthenticated probe's $t writes reached someone (or were not made)"; }
done
echo "ok: the unauthenticated probe saw 0 samples and its $(grep -c '^write' "$w/rogue.out") writers x 100 samples matched no one"
expect_line "$w/as-worker.out" "write tasks: refused"
expect_line "$w/as-worker.out" "write progress: refused"
for t in tasks results workers progress; do expect_line "$w/as-monitor.out" "write $t: refused"; done
expect_line "$w/as-monitor.out" "read tasks: refused"
expect_line "$w/as-monitor.out" "read results: refused"
grep -qE "^read workers: samples [1-9]" "$w/as-monitor.out" ||
  { cat "$w/as-monitor.out" >&2; fail "the monitor certificate could not read worker status (its role may)"; }
wait "$forger" || fail "the forger (its own permissions CA) could not join at all: the test proves nothing"
for t in tasks results workers progress; do
  grep -qE "^write $t: written [1-9][0-9]*, readers matched 0$" "$w/forger.out" ||
    { cat "$w/forger.out" >&2; fail "the forger's $t writes reached someone (or were not made)"; }
  expect_line "$w/forger.out" "read $t: samples 0, writers matched 0"
done
echo "ok: a worker certificate cannot publish tasks or progress, a monitor certificate cannot publish anything;" \
  "a worker certificate with permissions from a CA of its own sees nothing and reaches no one"
stop_all

# --spawn-workers with --worker-security; a plain flock-monitor, watching from before the start to
# after the end, sees nothing: no worker, no run.
"$mon" --once --json --domain "$d" --timeout 12 > "$w/plain-monitor.json" 2> "$w/plain-monitor.log" &
mpid=$!; pids+=($mpid)
"$coord" "$exp" --out "$w/spawned" --spawn-workers 2 --domain "$d" --security "$n/coordinator-1" \
  --worker-security "$n/worker-3" > "$w/spawned.log" 2>&1 || fail "secure --spawn-workers"
rc=0; wait "$mpid" || rc=$?
[ "$rc" = 1 ] && grep -q "no runs and no workers seen" "$w/plain-monitor.log" ||
  { cat "$w/plain-monitor.json" "$w/plain-monitor.log" >&2; fail "a plain flock-monitor saw the secure cluster (exit $rc)"; }
echo "ok: a plain monitor sees nothing of a secure run"
same "$w/spawned"
echo "ok: secure --spawn-workers 2 --worker-security is byte-identical"

# Refused files: exit 2, naming the file.
refused() {  # refused WHAT PATTERN CMD...: CMD exits 2 and its stderr matches PATTERN
  local what=$1 pattern=$2; shift 2
  local rc=0; timeout 20 "$@" > "$w/refused.out" 2> "$w/refused.log" || rc=$?
  [ "$rc" = 2 ] || { cat "$w/refused.log" >&2; fail "$what: exit $rc, not 2"; }
  grep -qE -e "$pattern" "$w/refused.log" || { cat "$w/refused.log" >&2; fail "$what: no message matching '$pattern'"; }
  echo "ok: $what refused: $(grep -E -m 1 -e "$pattern" "$w/refused.log")"
}
"$src/deploy/security/make-pki.sh" "$w/old" --coordinators 0 --workers 1 \
  --not-before 20200101000000 --not-after 20210101000000 > "$w/old.log" 2>&1 || fail "make-pki.sh (expired)"
refused "an expired certificate" "$w/old/nodes/worker-1/cert.pem: certificate expired" \
  "$worker" --domain "$d" --security "$w/old/nodes/worker-1"
"$src/deploy/security/make-pki.sh" "$w/other" --coordinators 0 --workers 1 > "$w/other.log" 2>&1 || fail "make-pki.sh (other)"
cp -r "$n/worker-1" "$w/foreign"
cp "$w/other/nodes/worker-1/cert.pem" "$w/other/nodes/worker-1/key.pem" "$w/foreign/"
refused "a certificate from another identity CA" "$w/foreign/cert.pem: .*not signed by the identity CA" \
  "$worker" --domain "$d" --security "$w/foreign"
cp -r "$n/worker-1" "$w/badperm"
openssl smime -sign -text -in "$w/badperm/permissions.xml" -out "$w/badperm/permissions.p7s" \
  -signer "$pki/ca/identity_ca.pem" -inkey "$pki/ca/identity_ca.key"
refused "permissions signed by the identity CA" "$w/badperm/permissions.p7s: is not signed by the permissions CA" \
  "$worker" --domain "$d" --security "$w/badperm"
refused "permissions signed by the identity CA (coordinator)" "permissions.p7s: is not signed by the permissions CA" \
  "$coord" "$exp" --out "$w/never" --workers --domain "$d" --security "$w/badperm"
[ -e "$w/never" ] && fail "a refused coordinator made its run directory"
refused "permissions signed by the identity CA (monitor)" "permissions.p7s: is not signed by the permissions CA" \
  "$mon" --once --domain "$d" --security "$w/badperm"
refused "--security without DDS" "--security is for runs over DDS" \
  "$coord" "$exp" --out "$w/never" --security "$n/coordinator-1"
refused "--spawn-workers --security without --worker-security" "needs --worker-security" \
  "$coord" "$exp" --out "$w/never" --spawn-workers 2 --security "$n/coordinator-1"
cp -r "$n/worker-1" "$w/nokey"; rm "$w/nokey/key.pem"
refused "a missing key" "$w/nokey/key.pem: does not exist" "$worker" --domain "$d" --security "$w/nokey"
cp "$n/worker-1/permissions.p7s" "$w/wrong-grant.p7s"
cp -r "$n/worker-2" "$w/wronggrant"; cp "$w/wrong-grant.p7s" "$w/wronggrant/permissions.p7s"
refused "another node's permissions" "$w/wronggrant/permissions.p7s: grants nothing to .*CN=worker-2" \
  "$worker" --domain "$d" --security "$w/wronggrant"
refused "a coordinator with a worker's folder" "worker-1/permissions.p7s does not allow this node to .*publish privflock/tasks" \
  "$coord" "$exp" --out "$w/wrongrole" --workers --domain "$d" --security "$n/worker-1"
refused "a worker with a monitor's folder" "monitor-1/permissions.p7s does not allow this node to .*publish privflock/workers" \
  "$worker" --domain "$d" --security "$n/monitor-1"
refused "security with a Discovery Server" "Discovery Server" \
  env ROS_DISCOVERY_SERVER=127.0.0.1:11811 "$worker" --domain "$d" --security "$n/worker-1"
refused "security with a Discovery Server profile" "Discovery Server.*not SIMPLE" \
  "$worker" --domain "$d" --profile "$src/deploy/fastdds/discovery-server.xml" --security "$n/worker-1"

# Rotation: worker-2's new certificate joins. Revocation: after --revoke worker-2, its
# old folder is shut out by the others (which have the new permissions CA and documents).
old_serial="$(openssl x509 -in "$n/worker-2/cert.pem" -noout -serial)"
"$src/deploy/security/make-pki.sh" "$pki" --rotate worker-2 > "$w/rotate.log" 2>&1 || fail "make-pki.sh --rotate"
[ "$old_serial" != "$(openssl x509 -in "$n/worker-2/cert.pem" -noout -serial)" ] || fail "--rotate kept the certificate"
cp -r "$n/worker-2" "$w/worker-2-kept"
start_worker worker-2 "$n/worker-2"
wait_for "joined DDS domain" "$w/worker-2.log" 20
"$mon" --once --json --domain "$d" --security "$n/monitor-1" --timeout 10 > "$w/rotated.json" 2> "$w/rotated.log" ||
  fail "flock-monitor after the rotation"
[ "$(jq -r '[.workers[].worker_id] | join(" ")' "$w/rotated.json")" = "worker-2" ] ||
  { cat "$w/rotated.json" >&2; fail "the rotated worker-2 was not seen"; }
stop_all
echo "ok: a rotated worker certificate joins"
"$src/deploy/security/make-pki.sh" "$pki" --revoke worker-2 > "$w/revoke.log" 2>&1 || fail "make-pki.sh --revoke"
[ -e "$n/worker-2" ] && fail "--revoke left the node's folder"
start_worker worker-2 "$w/worker-2-kept"
start_worker worker-1 "$n/worker-1"
wait_for "joined DDS domain" "$w/worker-1.log" 20
wait_for "joined DDS domain" "$w/worker-2.log" 20
sleep 2
"$mon" --once --json --domain "$d" --security "$n/monitor-1" --timeout 10 --settle 3 > "$w/revoked.json" 2> "$w/revoked.log" ||
  fail "flock-monitor after the revocation"
[ "$(jq -r '[.workers[].worker_id] | join(" ")' "$w/revoked.json")" = "worker-1" ] ||
  { cat "$w/revoked.json" >&2; fail "after --revoke worker-2 the monitor saw more than worker-1"; }
stop_all
echo "ok: a revoked worker (its old files) is shut out; the re-signed worker-1 joins"
echo "security: all passed"
