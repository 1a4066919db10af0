#!/usr/bin/env bash
# Every binary's --version exits 0 and names the build: "NAME VERSION", the
# commit the source tree is at (git rev-parse HEAD, "-dirty" when tracked files
# differ, as the build's generated header says), the arch, the compiler and the
# build id; --version needs no other argument (flock-disc's subcommand,
# flock-coordinator's experiment file). Then cmake/GitCommit.cmake on its own:
# "unknown" outside git, the commit in a repository, "-dirty" once a tracked
# file changes, and the header left untouched (same mtime) when nothing changed.
#   version_cli.sh SOURCE_DIR VERSION BINARY...
set -euo pipefail
src="$1"; version="$2"; shift 2
tmp="$(mktemp -d /tmp/privflock-version.XXXXXX)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
export GIT_CEILING_DIRECTORIES=/tmp

head_commit=unknown
if git -C "$src" rev-parse --verify -q HEAD > /dev/null 2>&1; then head_commit="$(git -C "$src" rev-parse HEAD)"; fi
n=0
for bin in "$@"; do
  name="$(basename "$bin")"
  set +e; "$bin" --version > "$tmp/out" 2> "$tmp/err"; rc=$?; set -e
  [ "$rc" = 0 ] || fail "$name --version: exit $rc: $(cat "$tmp/err")"
  [ "$(head -n 1 "$tmp/out")" = "$name $version" ] || fail "$name --version: first line '$(head -n 1 "$tmp/out")'"
  commit="$(sed -n 's/^commit: //p' "$tmp/out")"
  case "$commit" in
    "$head_commit"|"$head_commit-dirty") ;;
    *) fail "$name --version names commit '$commit', the source tree is at $head_commit" ;;
  esac
  grep -Eq '^arch: (baseline|x86-64-v3) \(PRIVFLOCK_ARCH=(auto|baseline|x86-64-v3)\)$' "$tmp/out" || fail "$name: no arch line"
  grep -Eq '^compiler: (gcc|clang) [0-9]' "$tmp/out" || fail "$name: no compiler line"
  short="${commit:0:12}"; case "$commit" in *-dirty) short="$short-dirty" ;; esac
  [ "$commit" != unknown ] || short=unknown
  grep -Eq "^build id: $version\+$short/(baseline|x86-64-v3)/" "$tmp/out" || fail "$name: build id: $(grep 'build id' "$tmp/out")"
  [ ! -s "$tmp/err" ] || fail "$name --version wrote to stderr: $(cat "$tmp/err")"
  n=$((n + 1))
done
[ $n -gt 0 ] || fail "no binary given"

# cmake/GitCommit.cmake
gen() { cmake -DSOURCE_DIR="$1" -DOUT="$tmp/h/git_commit.hpp" -P "$src/cmake/GitCommit.cmake"; }
commit_in_header() { sed -n 's/^#define PRIVFLOCK_GIT_COMMIT "\(.*\)"$/\1/p' "$tmp/h/git_commit.hpp"; }
mkdir -p "$tmp/plain" "$tmp/repo"
gen "$tmp/plain"; [ "$(commit_in_header)" = unknown ] || fail "outside git: $(commit_in_header)"
git -C "$tmp/repo" init -q
git -C "$tmp/repo" -c user.name=t -c user.email=t@t commit -q --allow-empty -m empty  # HEAD with no files
echo a > "$tmp/repo/f"; git -C "$tmp/repo" add f
git -C "$tmp/repo" -c user.name=t -c user.email=t@t commit -q -m one
c="$(git -C "$tmp/repo" rev-parse HEAD)"
gen "$tmp/repo"; [ "$(commit_in_header)" = "$c" ] || fail "clean repository: $(commit_in_header), expected $c"
touch -d '2000-01-01' "$tmp/h/git_commit.hpp"; before="$(stat -c %Y "$tmp/h/git_commit.hpp")"
echo untracked > "$tmp/repo/new"
gen "$tmp/repo"; [ "$(stat -c %Y "$tmp/h/git_commit.hpp")" = "$before" ] || fail "unchanged commit rewrote the header"
echo b > "$tmp/repo/f"
gen "$tmp/repo"; [ "$(commit_in_header)" = "$c-dirty" ] || fail "modified tree: $(commit_in_header)"
git -C "$tmp/repo" checkout -q f
gen "$tmp/repo"; [ "$(commit_in_header)" = "$c" ] || fail "restored tree: $(commit_in_header)"
echo "$((n + 1)) passed, 0 failed"
