#!/usr/bin/env bash
# The Debian package (make package) and the install rules:
#  - the .deb's control fields (dpkg-deb -f): name, version, amd64, the
#    dpkg-shlibdeps dependencies on the libraries it links, adduser and Python;
#  - its contents (dpkg-deb -c): binaries and Python launchers in /usr/bin, the
#    Python code, experiments, docs, units in /usr/lib/systemd/system, config in
#    /etc/privflock, every /etc file a conffile; no /opt, /usr/local, bytecode;
#  - its maintainer scripts: the privflock system user (postinst), removed on purge;
#  - the units and worker.env name installed paths (/usr/bin, /etc/privflock);
#  - lintian reports no error (where lintian is installed);
#  - installed into a scratch root (dpkg-deb -x: `dpkg --root` would run the
#    maintainer scripts chrooted there and want every dependency inside the
#    root), the installed flock-worker --version equals the build tree's, the
#    Python launchers find their code, and a tiny run with the installed
#    coordinator and two installed workers (over DDS: run inside
#    tests/netns-run.sh) gives files identical to the build tree's in-process run;
#  - cmake --install with DESTDIR and another prefix (/opt/privflock) gives
#    units and config for that prefix.
#   package_deb.sh PACKAGE.deb BUILD_DIR VERSION TINY_JSON DOMAIN
set -euo pipefail
deb="$1"; build="$2"; version="$3"; tiny="$4"; domain="$5"
tmp="$(mktemp -d /tmp/privflock-package.XXXXXX)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
passed=0; ok() { passed=$((passed + 1)); echo "ok: $*"; }

[ "$(basename "$deb")" = "privflock_${version}_amd64.deb" ] || fail "package file name $(basename "$deb")"
[ -s "$deb" ] || fail "no package $deb"

# Control fields.
[ "$(dpkg-deb -f "$deb" Package)" = privflock ] || fail "Package: $(dpkg-deb -f "$deb" Package)"
[ "$(dpkg-deb -f "$deb" Version)" = "$version" ] || fail "Version: $(dpkg-deb -f "$deb" Version)"
[ "$(dpkg-deb -f "$deb" Architecture)" = amd64 ] || fail "Architecture: $(dpkg-deb -f "$deb" Architecture)"
depends="$(dpkg-deb -f "$deb" Depends)"
for d in libfastrtps2.9 libfastcdr1 libbullet3.24 'libspdlog1\.10[a-z0-9-]*' libstdc\\+\\+6 libc6 adduser python3 python3-numpy python3-matplotlib; do
  grep -Eq "(^|, )$d( |,|$)" <<< "$depends" || fail "Depends lacks $d: $depends"
done
[ -n "$(dpkg-deb -f "$deb" Maintainer)" ] || fail "no Maintainer"
[ -n "$(dpkg-deb -f "$deb" Description)" ] || fail "no Description"
ok "control fields (Depends: $depends)"

# Contents.
dpkg-deb -c "$deb" | awk '{print $6}' | sed 's|^\./|/|' > "$tmp/files"
for f in /usr/bin/flock-coordinator /usr/bin/flock-worker /usr/bin/flock-monitor /usr/bin/flock-sim /usr/bin/flock-disc /usr/bin/flock-eval \
         /usr/bin/flock-plot /usr/bin/flock-import-torch-weights \
         /usr/share/privflock/python/plot/cli.py /usr/share/privflock/python/weights_format.py \
         /usr/share/privflock/experiments/quick.json /usr/share/privflock/experiments/sine.json \
         /usr/lib/systemd/system/flock-worker@.service /usr/lib/systemd/system/flock-discovery.service \
         /etc/privflock/worker.env /etc/privflock/fastdds/lan.xml /etc/privflock/fastdds/loopback.xml \
         /etc/privflock/fastdds/discovery-client.xml /etc/privflock/fastdds/discovery-server.xml \
         /usr/share/doc/privflock/README.md /usr/share/doc/privflock/deploy/README.md \
         /usr/share/doc/privflock/docs/design.md /usr/share/doc/privflock/copyright /usr/share/doc/privflock/changelog.gz; do
  grep -qxF "$f" "$tmp/files" || fail "the package lacks $f"
done
! grep -Eq '^/opt|^/usr/local|__pycache__|\.pyc$' "$tmp/files" || fail "unexpected files: $(grep -E '^/opt|^/usr/local|__pycache__|\.pyc$' "$tmp/files")"
dpkg-deb -c "$deb" | awk '$2 != "root/root" {print; bad=1} END {exit bad}' || fail "files not owned by root"
dpkg-deb -c "$deb" | grep -E ' \./usr/bin/flock-' | grep -qv '^-rwxr-xr-x' && fail "a program is not 0755"
ok "contents ($(wc -l < "$tmp/files") entries)"

# Maintainer scripts and conffiles.
dpkg-deb -e "$deb" "$tmp/control"
grep '^/etc/' "$tmp/files" | grep -v '/$' | sort > "$tmp/etc-files"
sort "$tmp/control/conffiles" > "$tmp/conffiles"
cmp -s "$tmp/etc-files" "$tmp/conffiles" || fail "conffiles $(tr '\n' ' ' < "$tmp/conffiles") != files in /etc $(tr '\n' ' ' < "$tmp/etc-files")"
for s in postinst prerm postrm; do [ -x "$tmp/control/$s" ] || fail "no executable $s"; sh -n "$tmp/control/$s" || fail "$s: syntax"; done
grep -q 'adduser --system' "$tmp/control/postinst" || fail "postinst does not create the system user"
grep -q 'purge' "$tmp/control/postrm" && grep -q 'deluser' "$tmp/control/postrm" || fail "postrm does not remove the user on purge"
! grep -v '^ *#' "$tmp/control/postinst" | grep -Eq 'systemctl (enable|start)' || fail "postinst enables or starts a unit"
ok "conffiles and maintainer scripts"

# Scratch root.
root="$tmp/root"
dpkg-deb -x "$deb" "$root"
unit="$root/usr/lib/systemd/system/flock-worker@.service"
grep -qx 'ExecStart=/usr/bin/flock-worker --name %H-%i $FLOCK_WORKER_ARGS' "$unit" || fail "unit ExecStart: $(grep ExecStart "$unit")"
grep -qx 'EnvironmentFile=-/etc/privflock/worker.env' "$unit" || fail "unit EnvironmentFile: $(grep EnvironmentFile "$unit")"
grep -q -- '-x /etc/privflock/fastdds/discovery-server.xml' "$root/usr/lib/systemd/system/flock-discovery.service" || fail "discovery unit profile"
for t in "$root"/usr/lib/systemd/system/* "$root"/etc/privflock/worker.env; do
  ! grep -Eq "/opt/|$build|@[A-Z_]+@" "$t" || fail "$t names a build or unconfigured path: $(grep -E "/opt/|$build|@[A-Z_]+@" "$t" | head -2)"
done
ok "units and worker.env name installed paths"

if command -v lintian > /dev/null; then
  lintian --no-cfg "$deb" > "$tmp/lintian" 2>&1 || true
  ! grep -q '^E: ' "$tmp/lintian" || fail "lintian errors: $(grep '^E: ' "$tmp/lintian")"
  ok "lintian: no error ($(grep -c '^W: ' "$tmp/lintian" || true) warnings)"
else
  echo "skip: lintian not installed (deploy/install-deps.sh installs it)"
fi

"$root/usr/bin/flock-worker" --version > "$tmp/v-installed" || fail "installed flock-worker --version: exit $?"
"$build/worker/flock-worker" --version > "$tmp/v-build"
cmp -s "$tmp/v-installed" "$tmp/v-build" || fail "installed --version differs: $(diff "$tmp/v-build" "$tmp/v-installed")"
grep -q '^commit: ' "$tmp/v-installed" || fail "no commit in --version"
"$root/usr/bin/flock-plot" --list > /dev/null || fail "installed flock-plot cannot find its code"
{ "$root/usr/bin/flock-import-torch-weights" 2>&1 || true; } | grep -q usage || fail "installed flock-import-torch-weights cannot find weights_format"
"$root/usr/bin/flock-sim" --experiment "$root/usr/share/privflock/experiments/quick.json" --hand-tuned > "$tmp/sim.json" \
  || fail "installed flock-sim on the installed quick.json"
ok "installed binaries run ($(sed -n 's/^build id: //p' "$tmp/v-installed"))"

# The same tiny run: build tree in-process, installed coordinator + 2 installed workers over DDS.
"$build/coordinator/flock-coordinator" "$tiny" --local-threads 2 --out "$tmp/run-build" > "$tmp/run-build.log" 2>&1 \
  || fail "build-tree run: $(tail -3 "$tmp/run-build.log")"
"$root/usr/bin/flock-coordinator" "$tiny" --spawn-workers 2 --worker-slots 1 --domain "$domain" --out "$tmp/run-installed" \
  > "$tmp/run-installed.log" 2>&1 || fail "installed run: $(tail -3 "$tmp/run-installed.log")"
[ "$(ls "$tmp/run-installed/workers" 2>/dev/null | wc -l)" -ge 2 ] || fail "the installed run spawned no workers"
for f in generations.jsonl discriminator.bin pretrain.json summary.json champions/min_F.csv champions/min_Y.csv; do
  cmp -s "$tmp/run-build/$f" "$tmp/run-installed/$f" || fail "$f of the installed run differs from the build tree's"
done
ok "installed run identical to the build tree's"

# cmake --install to another prefix, through DESTDIR.
DESTDIR="$tmp/destdir" cmake --install "$build" --prefix /opt/privflock > "$tmp/install.log" || fail "cmake --install: $(tail -3 "$tmp/install.log")"
o="$tmp/destdir/opt/privflock"
[ -x "$o/bin/flock-worker" ] && [ -x "$o/bin/flock-plot" ] || fail "no $o/bin/flock-worker or flock-plot"
grep -qx 'ExecStart=/opt/privflock/bin/flock-worker --name %H-%i $FLOCK_WORKER_ARGS' "$o/lib/systemd/system/flock-worker@.service" \
  || fail "/opt unit: $(grep ExecStart "$o/lib/systemd/system/flock-worker@.service")"
grep -qx 'EnvironmentFile=-/opt/privflock/etc/privflock/worker.env' "$o/lib/systemd/system/flock-worker@.service" || fail "/opt unit EnvironmentFile"
[ -f "$o/etc/privflock/fastdds/lan.xml" ] && [ -f "$o/etc/privflock/worker.env" ] && [ -f "$o/share/privflock/experiments/quick.json" ] \
  || fail "/opt layout"
! grep -rq "$tmp" "$o/lib" "$o/etc" || fail "DESTDIR leaked into the configured files"
"$o/bin/flock-plot" --list > /dev/null || fail "/opt flock-plot cannot find its code"
ok "cmake --install --prefix /opt/privflock (DESTDIR)"
echo "$passed passed, 0 failed"
