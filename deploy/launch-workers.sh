#!/usr/bin/env bash
# Starts (or stops) one flock-worker per host over ssh, and installs the
# privflock Debian package on every host.
#
#   deploy/launch-workers.sh HOSTS_FILE [options]
#   deploy/launch-workers.sh --deploy build/privflock_VERSION_amd64.deb HOSTS_FILE [options]
#
# HOSTS_FILE: one host per line, as ssh names it (host, user@host, an ssh
# config alias), optionally followed by that host's slot count; '#' starts a
# comment, blank lines are ignored:
#
#     # name          slots
#     node1           8
#     alice@node2             # --slots, else one slot per core
#
# Options:
#   --slots N              slots of hosts whose line has no count (default: the worker's, one per core)
#   --domain D             DDS domain (default: $FLOCK_DOMAIN, else 73)
#   --profile FILE         Fast DDS profile, a path on the remote hosts (e.g. .../deploy/fastdds/lan.xml)
#   --discovery-server A   set ROS_DISCOVERY_SERVER=A on the workers ("ip:port;..."; with discovery-client.xml)
#   --security DIR         DDS Security: the worker's node folder on the remote hosts (flock-worker
#                          --security; copied there from deploy/security/make-pki.sh's nodes/worker-N);
#                          %h in DIR is replaced by the remote host name, e.g. /etc/privflock/security/%h.
#                          Not with --discovery-server (Fast DDS 2.9.1 cannot combine them)
#   --lease S              the workers' liveliness lease in seconds (flock-worker --lease)
#   --worker PATH          flock-worker on the remote hosts (default: flock-worker on their PATH)
#   --state-dir DIR        remote folder for pid and log files (default: $PRIVFLOCK_STATE_DIR, else ~/.privflock)
#   --ssh CMD              how to reach a host: CMD HOST 'COMMAND LINE' (default: $FLOCK_SSH, else
#                          ssh -o BatchMode=yes -o ConnectTimeout=10); tests pass a stand-in here
#   --scp CMD              how to copy a file to a host: CMD FILE HOST:PATH (--deploy only; default:
#                          $FLOCK_SCP, else scp -q -o BatchMode=yes -o ConnectTimeout=10)
#   --deploy PACKAGE.deb   install the package on every host (copied into the state dir, then
#                          dpkg -i, as root or through sudo -n; missing dependencies from the host's
#                          apt sources), then (re)start the worker: a host that already has this
#                          very package (same version, same flock-worker binary) is left alone and
#                          only a missing worker is started; after an install a running worker is
#                          stopped as --stop does and started again on the new binary, and running
#                          flock-worker@ services are restarted (systemctl try-restart)
#   --stop                 stop the workers instead (SIGTERM: queued tasks handed back, running flights
#                          finished; a second SIGTERM after --stop-grace seconds hands those back too,
#                          SIGKILL after twice that)
#   --stop-grace S         default 20
#   --status               only report which hosts run a worker, and each host's installed privflock
#                          (package version and the build id of its flock-worker --version)
#
# One worker per host and domain: a host whose worker for the domain is
# already running is left alone, so running the script again is harmless
# (it starts only the missing ones). The worker is named after the remote
# host name and writes DIR/flock-worker-HOSTNAME-dDOMAIN.{pid,log} (keyed by
# host name, so a home folder shared over NFS works). Hosts are handled in
# parallel; one line per host is printed in file order, then a summary.
# Exit status: 0 when every host ended in the requested state, 1 otherwise,
# 2 for a bad command line or hosts file.
set -euo pipefail

usage() { sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; }
die() { echo "launch-workers: $*" >&2; exit 2; }

hosts_file=""; slots=""; domain="${FLOCK_DOMAIN:-73}"; profile=""; ds=""; lease=""; security=""
worker="flock-worker"; state_dir=""
ssh_cmd="${FLOCK_SSH:-ssh -o BatchMode=yes -o ConnectTimeout=10}"
scp_cmd="${FLOCK_SCP:-scp -q -o BatchMode=yes -o ConnectTimeout=10}"
action=start; grace=20; package=""
while [ $# -gt 0 ]; do
  case "$1" in
    --slots) slots="${2:?}"; shift 2 ;;
    --domain) domain="${2:?}"; shift 2 ;;
    --profile) profile="${2:?}"; shift 2 ;;
    --discovery-server) ds="${2:?}"; shift 2 ;;
    --lease) lease="${2:?}"; shift 2 ;;
    --security) security="${2:?}"; shift 2 ;;
    --worker) worker="${2:?}"; shift 2 ;;
    --state-dir) state_dir="${2:?}"; shift 2 ;;
    --ssh) ssh_cmd="${2:?}"; shift 2 ;;
    --scp) scp_cmd="${2:?}"; shift 2 ;;
    --deploy) action=deploy; package="${2:?}"; shift 2 ;;
    --stop) action=stop; shift ;;
    --status) action=status; shift ;;
    --stop-grace) grace="${2:?}"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    -*) die "unknown option $1 (see --help)" ;;
    *) [ -z "$hosts_file" ] || die "one hosts file only ($hosts_file, $1)"; hosts_file="$1"; shift ;;
  esac
done
[ -n "$hosts_file" ] || { usage >&2; exit 2; }
[ -r "$hosts_file" ] || die "cannot read hosts file $hosts_file"
is_uint() { case "$1" in ''|*[!0-9]*) return 1 ;; esac; }
is_uint "$domain" && [ "$domain" -le 232 ] || die "--domain must be 0..232, got '$domain'"
[ -z "$slots" ] || is_uint "$slots" || die "--slots must be a whole number, got '$slots'"
is_uint "$grace" || die "--stop-grace must be whole seconds, got '$grace'"
case "$ds" in *"'"*) die "--discovery-server must not hold a quote" ;; esac
[ -z "$security" ] || [ -z "$ds" ] ||
  die "--security cannot be combined with --discovery-server (Fast DDS 2.9.1 aborts); use a unicast-peers profile (deploy/fastdds/unicast-peers.xml)"

# Parse the hosts file: "host [slots]".
hosts=(); host_slots=(); n=0
while IFS= read -r line || [ -n "$line" ]; do
  n=$((n + 1))
  line="${line%%#*}"
  read -r h s extra <<< "$line" || true
  [ -n "${h:-}" ] || continue
  [ -z "${extra:-}" ] || die "$hosts_file:$n: expected 'HOST [SLOTS]', got '$line'"
  [ -z "${s:-}" ] || is_uint "$s" || die "$hosts_file:$n: slots must be a whole number, got '$s'"
  hosts+=("$h"); host_slots+=("${s:-$slots}")
done < "$hosts_file"
[ ${#hosts[@]} -gt 0 ] || die "no hosts in $hosts_file"

q() { printf "'%s'" "$(printf '%s' "$1" | sed "s/'/'\\\\''/g")"; }  # quote for the remote sh

# The command line run on one host (POSIX sh). Prints one status line.
remote_script() {  # remote_script ACTION SLOTS (ACTION: start, stop, status)
  local act="$1" s="$2"
  cat <<EOF
set -u
dir=$( [ -n "$state_dir" ] && q "$state_dir" || echo '"${PRIVFLOCK_STATE_DIR:-$HOME/.privflock}"' )
h=\$(hostname)
base="\$dir/flock-worker-\$h-d$domain"
pidf="\$base.pid"; log="\$base.log"
alive() {
  [ -f "\$pidf" ] || return 1
  p=\$(cat "\$pidf" 2>/dev/null); [ -n "\$p" ] || return 1
  kill -0 "\$p" 2>/dev/null || return 1
  ps -p "\$p" -o args= 2>/dev/null | grep -q flock-worker
}
EOF
  case "$act" in
    status) cat <<EOF
v=\$(dpkg-query -W -f='\${Version}' privflock 2>/dev/null) || v=""
w=\$(command -v $(q "$worker") 2>/dev/null) || w=""
b=""; [ -z "\$w" ] || b=\$("\$w" --version 2>/dev/null | sed -n 's/^build id: //p')
if [ -n "\$v" ]; then inst="privflock \$v"; else inst="privflock package not installed"; fi
[ -z "\$w" ] || inst="\$inst, $worker build \${b:-unknown}"
if alive; then echo "running (pid \$p); \$inst"; else echo "not running; \$inst"; exit 1; fi
EOF
      ;;
    start) cat <<EOF
mkdir -p "\$dir" || { echo "FAILED: cannot create \$dir"; exit 1; }
if alive; then echo "already running (pid \$p), left alone"; exit 0; fi
command -v $(q "$worker") > /dev/null 2>&1 || { echo "FAILED: $worker not found on \$h"; exit 1; }
FLOCK_DOMAIN=$domain; export FLOCK_DOMAIN
$( [ -n "$ds" ] && echo "ROS_DISCOVERY_SERVER=$(q "$ds"); export ROS_DISCOVERY_SERVER" )
echo "== \$(date '+%F %T') starting on \$h" >> "\$log"
nohup setsid $(q "$worker") --domain $domain --name "\$h" \
  $( [ -n "$s" ] && echo "--slots $s" ) $( [ -n "$lease" ] && echo "--lease $(q "$lease")" ) \
  $( [ -n "$profile" ] && echo "--profile $(q "$profile")" ) \
  $( [ -n "$security" ] && echo "--security \"\$(printf '%s' $(q "$security") | sed \"s/%h/\$h/g\")\"" ) >> "\$log" 2>&1 < /dev/null &
p=\$!
echo "\$p" > "\$pidf"
sleep 2
if alive; then echo "started (pid \$p$( [ -n "$s" ] && echo ", $s slots" ))"; exit 0; fi
rm -f "\$pidf"
echo "FAILED: the worker exited at once; \$log ends with:"
tail -n 5 "\$log" | sed 's/^/    /'
exit 1
EOF
      ;;
    stop) cat <<EOF
if ! alive; then rm -f "\$pidf"; echo "not running"; exit 0; fi
kill -TERM "\$p"
i=0; while alive && [ \$i -lt $((grace * 10)) ]; do sleep 0.1; i=\$((i + 1)); done
if alive; then kill -TERM "\$p"; i=0; while alive && [ \$i -lt $((grace * 10)) ]; do sleep 0.1; i=\$((i + 1)); done; fi
if alive; then kill -KILL "\$p"; sleep 0.2; echo "stopped (pid \$p, killed after $((2 * grace)) s)"; else echo "stopped (pid \$p)"; fi
rm -f "\$pidf"
EOF
      ;;
  esac
}

# --deploy: what the package is, read here: its version, the md5 of its
# usr/bin/flock-worker (how a host is found to have this very build), and
# that binary's build id when it runs on this machine.
if [ "$action" = deploy ]; then
  [ -r "$package" ] || die "cannot read package $package"
  command -v dpkg-deb > /dev/null || die "--deploy needs dpkg-deb on this machine"
  pkg_name="$(dpkg-deb -f "$package" Package 2>/dev/null)" || die "$package is not a Debian package"
  [ "$pkg_name" = privflock ] || die "$package is package '$pkg_name', not privflock"
  pkg_version="$(dpkg-deb -f "$package" Version)"
  case "$pkg_version" in ""|*[!A-Za-z0-9.+~:-]*) die "$package: odd version '$pkg_version'" ;; esac
  pkg_tmp="$(mktemp -d "${TMPDIR:-/tmp}/launch-workers-pkg.XXXXXX")"
  dpkg-deb -e "$package" "$pkg_tmp/control"
  pkg_md5="$(sed -n 's|^\([0-9a-f]\{32\}\)  usr/bin/flock-worker$|\1|p' "$pkg_tmp/control/md5sums")"
  pkg_build=""
  if [ -n "$pkg_md5" ] && dpkg-deb --fsys-tarfile "$package" | tar -xO ./usr/bin/flock-worker > "$pkg_tmp/w" 2> /dev/null; then
    chmod +x "$pkg_tmp/w"
    pkg_build="$("$pkg_tmp/w" --version 2> /dev/null | sed -n 's/^build id: //p')" || true
  fi
  rm -rf "$pkg_tmp"
  [ -n "$pkg_md5" ] || die "$package has no usr/bin/flock-worker"
  pkg_build="${pkg_build:-unknown}"
  pkg_file="$(basename "$package")"
  case "$pkg_file" in *[!A-Za-z0-9._+~-]*) pkg_file="privflock.deb" ;; esac
fi

# --deploy, step 1 on a host: does it have this package already? Prints
# "same", or "differs" and what is installed.
deploy_check_script() {
  cat <<EOF
set -u
dir=$( [ -n "$state_dir" ] && q "$state_dir" || echo '"${PRIVFLOCK_STATE_DIR:-$HOME/.privflock}"' )
mkdir -p "\$dir" || { echo "FAILED: cannot create \$dir"; exit 1; }
v=\$(dpkg-query -W -f='\${Version}' privflock 2>/dev/null) || v=""
w=\$(command -v flock-worker 2>/dev/null) || w=""
m=""; [ -z "\$w" ] || m=\$(md5sum "\$w" 2>/dev/null | cut -d' ' -f1)
if [ "\$v" = $(q "$pkg_version") ] && [ "\$m" = $pkg_md5 ]; then echo same; else echo "differs (installed: \${v:-none})"; fi
EOF
}

# --deploy, step 2: install the copied package (dpkg -i, then apt-get -f for
# missing dependencies), restart running flock-worker@ services. One line.
deploy_install_script() {  # deploy_install_script REMOTE_PATH (relative: to the remote home)
  cat <<EOF
set -u
deb=$(q "$1")
case "\$deb" in /*) ;; *) deb="\$HOME/\$deb" ;; esac
if [ "\$(id -u)" = 0 ]; then su=""; elif command -v sudo > /dev/null 2>&1; then su="sudo -n"; else
  rm -f "\$deb"; echo "FAILED: not root, and no sudo to install with"; exit 1; fi
log="\$deb.log"
if ! \$su env DEBIAN_FRONTEND=noninteractive dpkg -i "\$deb" > "\$log" 2>&1; then
  \$su env DEBIAN_FRONTEND=noninteractive apt-get install -f -y -q --no-install-recommends >> "\$log" 2>&1 || true
fi
rm -f "\$deb"
v=\$(dpkg-query -W -f='\${Version} \${Status}' privflock 2>/dev/null) || v=""
if [ "\$v" != $(q "$pkg_version install ok installed") ]; then
  echo "FAILED: privflock $pkg_version is not installed (dpkg: \${v:-nothing}); \$log ends with:"
  tail -n 5 "\$log" | sed 's/^/    /'; exit 1
fi
rm -f "\$log"
if [ -d /run/systemd/system ] && command -v systemctl > /dev/null 2>&1; then
  \$su systemctl try-restart 'flock-worker@*.service' > /dev/null 2>&1 || true
fi
echo "installed privflock $pkg_version"
EOF
}

# --deploy on one host: check, copy, install, then stop the worker this script
# started (it runs the old binary) and start it again. Prints the host's line.
deploy_host() {  # deploy_host INDEX
  local i="$1" h="${hosts[$1]}" out rc=0 remote_deb done_what
  out="$("${ssh_argv[@]}" "$h" "$(deploy_check_script)" 2>&1 < /dev/null)" || rc=$?
  [ $rc -eq 0 ] || { echo "FAILED (exit $rc): ${out:-no answer}"; return 1; }
  done_what="already installed privflock $pkg_version (build $pkg_build), left alone"
  if [ "$out" != same ]; then
    remote_deb="$( [ -n "$state_dir" ] && echo "$state_dir" || echo .privflock )/$pkg_file"
    out="$("${scp_argv[@]}" "$package" "$h:$remote_deb" 2>&1 < /dev/null)" || rc=$?
    [ $rc -eq 0 ] || { echo "FAILED: copying $pkg_file (exit $rc): $out"; return 1; }
    out="$("${ssh_argv[@]}" "$h" "$(deploy_install_script "$remote_deb")" 2>&1 < /dev/null)" || rc=$?
    [ $rc -eq 0 ] || { case "$out" in FAILED*) echo "$out" ;; *) echo "FAILED (exit $rc): ${out:-no answer}" ;; esac; return 1; }
    done_what="$out (build $pkg_build)"
    out="$("${ssh_argv[@]}" "$h" "$(remote_script stop "")" 2>&1 < /dev/null)" || rc=$?
    [ $rc -eq 0 ] || { echo "$done_what; FAILED to stop the old worker (exit $rc): $out"; return 1; }
    case "$out" in stopped*) done_what="$done_what; old worker $out" ;; esac
  fi
  out="$("${ssh_argv[@]}" "$h" "$(remote_script start "${host_slots[$i]}")" 2>&1 < /dev/null)" || rc=$?
  [ $rc -eq 0 ] || { echo "$done_what; worker FAILED: ${out#FAILED: }"; return 1; }
  echo "$done_what; worker $out"
}

read -r -a ssh_argv <<< "$ssh_cmd"
read -r -a scp_argv <<< "$scp_cmd"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/launch-workers.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT
jobs_pids=()
for i in "${!hosts[@]}"; do
  (
    rc=0
    if [ "$action" = deploy ]; then
      out="$(deploy_host "$i")" || rc=$?
    else
      out="$("${ssh_argv[@]}" "${hosts[$i]}" "$(remote_script "$action" "${host_slots[$i]}")" 2>&1 < /dev/null)" || rc=$?
    fi
    [ -n "$out" ] || out="FAILED: no answer (ssh exit $rc)"
    [ $rc -eq 0 ] || case "$out" in *FAILED*|"not running"*) ;; *) out="FAILED (exit $rc): $out" ;; esac
    printf '%s\n' "$out" > "$tmp/$i.out"; echo $rc > "$tmp/$i.rc"
  ) &
  jobs_pids+=($!)
done
for p in "${jobs_pids[@]}"; do wait "$p" || true; done

bad=0; declare -A count=()
for i in "${!hosts[@]}"; do
  out="$(cat "$tmp/$i.out")"; rc="$(cat "$tmp/$i.rc")"
  printf '%s: %s\n' "${hosts[$i]}" "$out"
  [ "$rc" = 0 ] || bad=$((bad + 1))
  first="${out%%$'\n'*}"; key="${first%% (*}"; key="${key%%:*}"; key="${key%%,*}"; key="${key%%;*}"
  if [ "$action" = deploy ]; then
    case "$first" in FAILED*) key=failed ;; *FAILED*) key="installed, worker failed" ;;
      already*) key="already installed" ;; *) key=installed ;; esac
  fi
  count[$key]=$(( ${count[$key]:-0} + 1 ))
done
summary=""
for k in "${!count[@]}"; do summary+="${summary:+, }${count[$k]} $k"; done
echo "launch-workers ($action, domain $domain): ${#hosts[@]} host(s): $summary"
[ $bad -eq 0 ]
