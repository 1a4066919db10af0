#!/usr/bin/env bash
# Runs a command inside a private network namespace so that no DDS traffic can
# leave this machine (DEVELOPERS.md "Network safety"): only `lo` exists there,
# with multicast on and a 224.0.0.0/4 route through it; and, where it can, with
# a private /dev/shm (below).
#
# Where a namespace cannot be made (not root, or unshare forbidden), it falls
# back to the loopback-only Fast DDS profile (deploy/fastdds/loopback.xml),
# says so, and runs the command with that profile as the default.
#
#   tests/netns-run.sh ctest --test-dir build
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

if [ "${PRIVFLOCK_IN_NETNS:-}" = 1 ]; then exec "$@"; fi

# The namespace's ephemeral ports (ip_local_port_range is per network
# namespace) are the well-known RTPS ports of domains 74-100, which no test
# uses: 7400 + 250 d + (0..249). Linux's default range, 32768-60999,
# holds the ports of domains 102-213, where most tests run, so a socket that
# one process bound to port 0 could take another test's well-known port and
# receive its traffic: a Cyclone follower on domain 180 read a progress sample
# of coordinator_dds's run on domain 201 while both ran under ctest -j2. The
# default domain 73 and the domains below it stay clear as well.
export PRIVFLOCK_EPHEMERAL_PORTS="25900 32600"

# Where a mount namespace can be made too, the command also gets a private,
# empty /dev/shm: Fast DDS's shared-memory transport names its segments by
# domain and port, and `unshare -n` alone does not separate them, so two suites
# running at once (two checkouts, a CI runner shared by jobs) could reach each
# other's segments, and segments left by killed processes would outlive the run.
if unshare -n -m --propagation private sh -c 'mount -t tmpfs -o mode=1777 tmpfs /dev/shm' 2>/dev/null; then
  export PRIVFLOCK_IN_NETNS=1
  exec unshare -n -m --propagation private bash -c '
    set -e
    mount -t tmpfs -o mode=1777 tmpfs /dev/shm
    echo "$PRIVFLOCK_EPHEMERAL_PORTS" > /proc/sys/net/ipv4/ip_local_port_range
    ip link set lo up
    ip link set lo multicast on
    ip route add 224.0.0.0/4 dev lo
    exec "$@"' netns-run "$@"
fi

if unshare -n true 2>/dev/null; then
  export PRIVFLOCK_IN_NETNS=1
  exec unshare -n bash -c '
    set -e
    echo "$PRIVFLOCK_EPHEMERAL_PORTS" > /proc/sys/net/ipv4/ip_local_port_range
    ip link set lo up
    ip link set lo multicast on
    ip route add 224.0.0.0/4 dev lo
    exec "$@"' netns-run "$@"
fi

echo "netns-run: cannot create a network namespace here (need root and unshare);" \
     "falling back to the loopback-only Fast DDS profile $here/deploy/fastdds/loopback.xml" >&2
export FASTRTPS_DEFAULT_PROFILES_FILE="$here/deploy/fastdds/loopback.xml"
export PRIVFLOCK_LOOPBACK_ONLY=1
exec "$@"
