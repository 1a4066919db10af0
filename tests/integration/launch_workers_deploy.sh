#!/usr/bin/env bash
# deploy/launch-workers.sh --deploy / --status / --stop end to end on fake
# hosts (fakehost-ssh, fakehost-scp: a folder per host as its root, through
# FLOCK_SSH / FLOCK_SCP; dpkg -i there unpacks into that root):
#  - --status before anything: "not running; privflock package not installed", exit 1;
#  - --deploy installs on every host in parallel and starts a worker on each,
#    one line per host; an unreachable host is reported FAILED (exit 1) and
#    does not stop the others;
#  - the workers are the installed flock-worker, and flock-monitor sees them
#    advertise the package's build id;
#  - --deploy again copies and installs nothing and leaves the workers alone (idempotent);
#  - --status names each host's installed version and build;
#  - a new package (another version) is installed and the workers restarted on it;
#  - --stop stops them.
# Real flock-worker processes on DDS domain DOMAIN: run inside tests/netns-run.sh.
#   launch_workers_deploy.sh SOURCE_DIR PACKAGE.deb DOMAIN
set -euo pipefail
src="$1"; deb="$2"; domain="$3"
tmp="$(mktemp -d /tmp/privflock-deploy.XXXXXX)"
export FAKEHOSTS="$tmp/hosts"
export FLOCK_SSH="$src/tests/integration/fakehost-ssh"
export FLOCK_SCP="$src/tests/integration/fakehost-scp"
launch="$src/deploy/launch-workers.sh"
cleanup() {
  "$launch" "$tmp/hosts.txt" --domain "$domain" --stop --stop-grace 2 > /dev/null 2>&1 || true
  for p in "$FAKEHOSTS"/*/home/.privflock/*.pid; do [ -f "$p" ] && kill -KILL "$(cat "$p")" 2> /dev/null || true; done
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
passed=0; ok() { passed=$((passed + 1)); echo "ok: $*"; }

# Stubs: dpkg -i unpacks into the fake root and records the version;
# dpkg-query -W answers from that record.
mkdir -p "$FAKEHOSTS/stubs" "$FAKEHOSTS/node1" "$FAKEHOSTS/node2"
cat > "$FAKEHOSTS/stubs/dpkg" <<'EOF'
#!/bin/sh
[ "$1" = -i ] && [ -f "$2" ] || { echo "stub dpkg: only dpkg -i FILE" >&2; exit 2; }
db="$FAKEHOST_ROOT/var/lib/fake-dpkg"; mkdir -p "$db"
dpkg-deb -x "$2" "$FAKEHOST_ROOT" || exit 1
dpkg-deb -f "$2" Version > "$db/privflock.version"
echo "$(dpkg-deb -f "$2" Version)" >> "$db/installs.log"
EOF
cat > "$FAKEHOSTS/stubs/dpkg-query" <<'EOF'
#!/bin/sh
v="$FAKEHOST_ROOT/var/lib/fake-dpkg/privflock.version"
[ -f "$v" ] || exit 1
case "$*" in *Status*) printf '%s install ok installed' "$(cat "$v")" ;; *) printf '%s' "$(cat "$v")" ;; esac
EOF
printf '#!/bin/sh\necho "$FAKEHOST_NAME"\n' > "$FAKEHOSTS/stubs/hostname"
chmod +x "$FAKEHOSTS"/stubs/*
printf '# fake hosts\nnode1 1\nnode2   1   # a comment\n' > "$tmp/hosts.txt"
printf 'node1 1\nnode2 1\nnode3 1\n' > "$tmp/hosts-with-down.txt"   # node3 has no folder: unreachable

version="$(dpkg-deb -f "$deb" Version)"
pkg_tmp="$tmp/pkg"; mkdir -p "$pkg_tmp"
dpkg-deb --fsys-tarfile "$deb" | tar -xO ./usr/bin/flock-worker > "$pkg_tmp/flock-worker"; chmod +x "$pkg_tmp/flock-worker"
build_id="$("$pkg_tmp/flock-worker" --version | sed -n 's/^build id: //p')"
[ -n "$build_id" ] || fail "no build id in the package's flock-worker --version"
ere() { printf '%s' "$1" | sed 's/[]$*.^+?(){}|\\[]/\\&/g'; }  # a literal for grep -E
rb="$(ere "$build_id")"; rv="$(ere "$version")"

set +e; out="$("$launch" "$tmp/hosts.txt" --domain "$domain" --status)"; rc=$?; set -e
[ $rc = 1 ] || fail "--status before deploy: exit $rc: $out"
[ "$(grep -c ': not running; privflock package not installed$' <<< "$out")" = 2 ] || fail "--status before deploy: $out"
ok "--status before deploy"

set +e; out="$("$launch" --deploy "$deb" "$tmp/hosts-with-down.txt" --domain "$domain" --lease 1.5)"; rc=$?; set -e
echo "$out"
[ $rc = 1 ] || fail "--deploy with an unreachable host: exit $rc"
for h in node1 node2; do
  grep -Eq "^$h: installed privflock $rv \(build $rb\); worker started \(pid [0-9]+, 1 slots\)$" <<< "$out" \
    || fail "--deploy on $h: $out"
  [ -x "$FAKEHOSTS/$h/usr/bin/flock-worker" ] && [ -f "$FAKEHOSTS/$h/etc/privflock/worker.env" ] || fail "$h: nothing installed"
  [ ! -e "$FAKEHOSTS/$h/home/.privflock/$(basename "$deb")" ] || fail "$h: the copied package was left behind"
  pid="$(cat "$FAKEHOSTS/$h/home/.privflock/flock-worker-$h-d$domain.pid")"
  [ "$(readlink "/proc/$pid/exe")" = "$FAKEHOSTS/$h/usr/bin/flock-worker" ] || fail "$h runs $(readlink "/proc/$pid/exe"), not the installed worker"
done
grep -Eq '^node3: FAILED' <<< "$out" || fail "unreachable node3 not reported: $out"
grep -q '3 host(s): ' <<< "$out" && grep -q '2 installed' <<< "$out" && grep -q '1 failed' <<< "$out" || fail "summary: $(tail -1 <<< "$out")"
ok "--deploy: 2 installed and started, the unreachable host FAILED"

"$FAKEHOSTS/node1/usr/bin/flock-monitor" --once --json --domain "$domain" --timeout 15 --settle 2 > "$tmp/monitor.json" \
  || fail "flock-monitor saw nothing"
for h in node1 node2; do
  got="$(/usr/bin/python3 -c "import json,sys; w=[w for w in json.load(open('$tmp/monitor.json'))['workers'] if w['worker_id']=='$h']; print(w[0]['build_id'] if w else 'absent')")"
  [ "$got" = "$build_id" ] || fail "flock-monitor: worker $h advertises build '$got', expected $build_id"
done
ok "flock-monitor sees both workers with build id $build_id"

out="$("$launch" --deploy "$deb" "$tmp/hosts.txt" --domain "$domain")" || fail "second --deploy: $out"
echo "$out"
[ "$(grep -Ec "^node[12]: already installed privflock $rv \(build $rb\), left alone; worker already running \(pid [0-9]+\), left alone$" <<< "$out")" = 2 ] \
  || fail "second --deploy not idempotent: $out"
for h in node1 node2; do
  [ "$(wc -l < "$FAKEHOSTS/$h/var/lib/fake-dpkg/installs.log")" = 1 ] || fail "$h: installed twice"
  [ "$(wc -l < "$FAKEHOSTS/$h/scp.log")" = 1 ] || fail "$h: copied twice"
done
ok "--deploy again: nothing copied, installed or restarted"

out="$("$launch" "$tmp/hosts.txt" --domain "$domain" --status)" || fail "--status: $out"
[ "$(grep -Ec "^node[12]: running \(pid [0-9]+\); privflock $rv, flock-worker build $rb$" <<< "$out")" = 2 ] || fail "--status: $out"
ok "--status names the installed version and build"

# A new package: same binaries, another version.
dpkg-deb -R "$deb" "$tmp/v2"
sed -i "s/^Version: .*/Version: $version+test2/" "$tmp/v2/DEBIAN/control"
dpkg-deb --root-owner-group -b "$tmp/v2" "$tmp/privflock_${version}+test2_amd64.deb" > /dev/null
old1="$(cat "$FAKEHOSTS/node1/home/.privflock/flock-worker-node1-d$domain.pid")"
out="$("$launch" --deploy "$tmp/privflock_${version}+test2_amd64.deb" "$tmp/hosts.txt" --domain "$domain" --lease 1.5 --stop-grace 5)" \
  || fail "--deploy of a new version: $out"
echo "$out"
[ "$(grep -Ec "^node[12]: installed privflock $rv\+test2 \(build $rb\); old worker stopped \(pid [0-9]+\); worker started \(pid [0-9]+, 1 slots\)$" <<< "$out")" = 2 ] \
  || fail "--deploy of a new version: $out"
new1="$(cat "$FAKEHOSTS/node1/home/.privflock/flock-worker-node1-d$domain.pid")"
[ "$new1" != "$old1" ] && ! kill -0 "$old1" 2> /dev/null || fail "node1's old worker $old1 still runs (new $new1)"
out="$("$launch" "$tmp/hosts.txt" --domain "$domain" --status)" || fail "--status: $out"
[ "$(grep -c "privflock $version+test2, flock-worker build" <<< "$out")" = 2 ] || fail "--status after the upgrade: $out"
ok "a new version: installed, workers restarted on it"

out="$("$launch" "$tmp/hosts.txt" --domain "$domain" --stop --stop-grace 5)" || fail "--stop: $out"
[ "$(grep -c ': stopped' <<< "$out")" = 2 ] || fail "--stop: $out"
ok "--stop"
echo "$passed passed, 0 failed"
