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
    ip link set lo up
    ip link set lo multicast on
    ip route add 224.0.0.0/4 dev lo
    exec "$@"' netns-run "$@"
fi

if unshare -n true 2>/dev/null; then
  export PRIVFLOCK_IN_NETNS=1
  exec unshare -n bash -c '
    set -e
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
