#!/usr/bin/env bash
# Installs every Debian package privflock needs to build, test, benchmark and
# demo. Idempotent and non-interactive: packages already present are skipped
# without touching apt; otherwise it runs `apt-get update` once and installs
# the missing ones. Needs root (or sudo) only when something is missing.
#
#   deploy/install-deps.sh          # everything (build + tests + benchmarks)
#   deploy/install-deps.sh --check  # list what is missing, install nothing
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ccache pkg-config git
  # DDS
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools default-jre-headless
  # DDS Security: the security files are checked with OpenSSL; deploy/security/make-pki.sh uses its CLI
  libssl-dev openssl
  # another vendor's DDS for the interoperability tests (tests/interop): Eclipse Cyclone DDS 0.10 and its idlc
  cyclonedds-dev cyclonedds-tools
  # physics, maths, logging, config, command lines
  libbullet-dev libeigen3-dev libspdlog-dev nlohmann-json3-dev libcli11-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev libpagmo-dev
  # make fuzz: clang with libFuzzer and the sanitizer runtimes
  clang-14 libclang-rt-14-dev
  # network namespaces for DDS tests, terminal tests
  iproute2 util-linux tmux procps jq
  # weights importer, PyTorch comparison test, plots (Debian's python3)
  python3 python3-numpy python3-torch python3-matplotlib
  # Debian package (make package: dpkg-shlibdeps, fakeroot) and its checks
  dpkg-dev fakeroot lintian adduser
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ "${1:-}" = "--check" ]; then
  if [ ${#missing[@]} -eq 0 ]; then echo "install-deps: all ${#packages[@]} packages present"; exit 0; fi
  echo "install-deps: missing: ${missing[*]}"; exit 1
fi

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then sudo_cmd=(sudo); else
    echo "install-deps: missing packages (${missing[*]}) and not root; run as root" >&2; exit 1
  fi
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
