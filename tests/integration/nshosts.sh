# shellcheck shell=bash
# Simulated hosts for multi-host tests (source it; bash). Every "host" is a set
# of private namespaces held open by one sleeping process: its own network
# namespace (lo + eth0 on a private bridge), its own mount namespace with a
# private /dev/shm (so no shared memory crosses hosts, as between real
# machines), and its own UTS namespace (its own hostname, so Fast DDS computes
# a distinct host id). The bridge lives in a "switch" namespace of its own.
# Nothing is created in the caller's network namespace and nothing touches
# the machine's real interfaces; ns_cleanup kills the holders and every
# namespace, veth and bridge disappears with them.
#
#   ns_init WORKDIR            the switch (bridge br0) and WORKDIR/hosts/
#   ns_host NAME ADDR/PREFIX   a host on the bridge (eth0 = ADDR)
#   ns_exec NAME CMD...        run CMD on host NAME (like ssh NAME CMD)
#   ns_start NAME CMD...       start CMD on host NAME in the background; $ns_started is
#                              CMD's own pid (signals reach it, not a wrapper shell)
#   ns_link NAME up|down       plug / unplug NAME's cable (the switch side)
#   ns_multicast NAME on|off   allow / forbid multicast to and from NAME (eth0 and switch port)
#   ns_cleanup                 kill everything started on the hosts, and the hosts
#
# ns_init also starts a reaper outside the caller's process tree: if the
# caller dies without cleaning up (SIGKILL, a test timeout), the reaper kills
# what runs on the hosts and the hosts themselves within a second or two.
#
# WORKDIR/hosts/NAME.pid holds the holder's pid; tests/integration/nshost-ssh
# turns that into an ssh-like command for deploy/launch-workers.sh --ssh.

ns_dir=""
ns_pids=()

ns_holder() {  # ns_holder FLAGS... : start a sleeping holder in new namespaces; its pid in $ns_last
  unshare "$@" sh -c 'exec sleep 100000' > /dev/null 2>&1 &
  ns_last=$!
  ns_pids+=("$ns_last")
}

ns_wait_holder() {  # ns_wait_holder PID: wait until PID runs in its own namespaces
  local self; self="$(readlink /proc/self/ns/net)"
  for _ in $(seq 1 200); do
    if [ "$(readlink "/proc/$1/ns/net" 2>/dev/null)" != "$self" ] &&
       [ "$(cat "/proc/$1/comm" 2>/dev/null)" = sleep ]; then return 0; fi
    sleep 0.01
  done
  return 1
}

ns_init() {
  ns_dir="$1"
  mkdir -p "$ns_dir/hosts"
  local sw; ns_holder -n; sw=$ns_last
  ns_wait_holder "$sw" || return 1
  readlink /proc/self/ns/net > "$ns_dir/hosts/caller.netns"
  ns_record switch "$sw"
  ns_start_reaper $$
  nsenter -t "$sw" -n sh -ec '
    ip link set lo up
    ip link add br0 type bridge mcast_snooping 0
    ip link set br0 up'
}

ns_pid() { cat "$ns_dir/hosts/$1.pid"; }

# ns_record NAME PID: the holder's pid and its network namespace (hosts/NAME.pid,
# hosts/NAME.netns). Cleanup finds a host's processes by that namespace, so it
# works after the holder died and never touches a reused pid.
ns_record() {
  readlink "/proc/$2/ns/net" > "$ns_dir/hosts/$1.netns"
  echo "$2" > "$ns_dir/hosts/$1.pid"
}

ns_host() {  # ns_host NAME ADDR/PREFIX
  local name="$1" addr="$2" pid sw
  sw="$(ns_pid switch)"
  ns_holder -n -m -u --propagation private; pid=$ns_last
  ns_wait_holder "$pid" || return 1
  ns_record "$name" "$pid"
  nsenter -t "$pid" -m -u sh -ec "mount -t tmpfs -o size=512m,mode=1777 tmpfs /dev/shm; hostname '$name'"
  nsenter -t "$sw" -n ip link add "p-$name" type veth peer name eth0 netns "$pid"
  nsenter -t "$sw" -n sh -ec "ip link set 'p-$name' master br0; ip link set 'p-$name' up"
  nsenter -t "$pid" -n sh -ec "
    ip link set lo up
    ip addr add '$addr' dev eth0
    ip link set eth0 up
    ip route add 224.0.0.0/4 dev eth0"
}

ns_exec() {  # ns_exec NAME CMD...
  local pid; pid="$(ns_pid "$1")"; shift
  nsenter -t "$pid" -n -m -u -- "$@"
}

ns_start() {  # ns_start NAME CMD... (nsenter without a PID namespace execs CMD in place: $! is CMD)
  local pid; pid="$(ns_pid "$1")"; shift
  nsenter -t "$pid" -n -m -u -- "$@" &
  ns_started=$!
}

ns_link() { nsenter -t "$(ns_pid switch)" -n ip link set "p-$1" "$2"; }

ns_multicast() {  # ns_multicast NAME on|off: the host's eth0 and its switch port (mcast_flood)
  nsenter -t "$(ns_pid switch)" -n bridge link set dev "p-$1" mcast_flood "$2"
  if [ "$2" = off ]; then
    ns_exec "$1" sh -c 'ip link set eth0 multicast off; ip route del 224.0.0.0/4 dev eth0 2>/dev/null || true'
  else
    ns_exec "$1" sh -c 'ip link set eth0 multicast on; ip route replace 224.0.0.0/4 dev eth0'
  fi
}

ns_procs() {  # pids of every process in a host's recorded network namespace (holders included)
  local f ns caller d
  caller="$(cat "$ns_dir/hosts/caller.netns" 2>/dev/null)" || return 0
  for f in "$ns_dir"/hosts/*.netns; do
    [ -f "$f" ] && [ "$f" != "$ns_dir/hosts/caller.netns" ] || continue
    ns="$(cat "$f")"
    [ -n "$ns" ] && [ "$ns" != "$caller" ] || continue  # never the caller's own namespace
    for d in /proc/[0-9]*; do
      [ "$(readlink "$d/ns/net" 2>/dev/null)" = "$ns" ] && echo "${d#/proc/}"
    done
  done
}

ns_kill_hosts() {  # every process on the hosts, holders last
  local p holders=" "
  for f in "$ns_dir"/hosts/*.pid; do [ -f "$f" ] && holders+="$(cat "$f") "; done
  for p in $(ns_procs); do [[ "$holders" == *" $p "* ]] || kill -TERM "$p" 2>/dev/null || true; done
  sleep 0.3
  for p in $(ns_procs); do kill -KILL "$p" 2>/dev/null || true; done  # the holders too: still in their namespace
  return 0
}

ns_start_reaper() {  # ns_start_reaper OWNER_PID: a detached watcher that cleans up once OWNER_PID is gone
  local owner="$1" dir="$ns_dir" self="${BASH_SOURCE[0]}"
  setsid -f bash -c '
    source "$1"; ns_dir="$2"
    while kill -0 "$3" 2>/dev/null && [ -d "$ns_dir/hosts" ]; do sleep 1; done
    [ -d "$ns_dir/hosts" ] && ns_kill_hosts
    exit 0' ns-reaper "$self" "$dir" "$owner" < /dev/null > /dev/null 2>&1
}

ns_cleanup() {
  local p
  local recorded=" "
  if [ -n "$ns_dir" ]; then
    for f in "$ns_dir"/hosts/*.pid; do [ -f "$f" ] && recorded+="$(cat "$f") "; done
    ns_kill_hosts
  fi
  # A holder that never got recorded (its host failed half-way) is killed here;
  # recorded ones are gone already (their pids may be reused by now: not again).
  for p in "${ns_pids[@]}"; do
    [[ "$recorded" == *" $p "* ]] || { [ "$(cat "/proc/$p/comm" 2>/dev/null)" = sleep ] && kill -KILL "$p" 2>/dev/null; }
  done
  for p in "${ns_pids[@]}"; do wait "$p" 2>/dev/null || true; done
  ns_pids=()
  [ -n "$ns_dir" ] && rm -rf "$ns_dir/hosts"  # also tells the reaper its work is done
  return 0
}
