#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The README's two commands on a fresh Debian 12 machine: debootstraps a minbase root of bookworm (from the
# archive this machine's apt uses), clones this repository's HEAD into it and runs, inside it (chroot, /proc,
# /sys and /dev mounted), `scripts/main-job.sh` and/or `scripts/test.sh`, timing each. A package deps.sh forgets,
# a tool a test runs that only the developer's machine had, or a test that needs what a fresh root lacks (a
# `localhost` line in /etc/hosts) fails here. Needs root and debootstrap; exits 77 (skipped) without them.
#   scripts/fresh-root-check.sh [--commands main|test|both] [--root DIR] [--keep] [--debs-cache DIR]
#                               [--ccache DIR] [--no-hosts] [--log DIR]
#     --commands   which README commands to run (default both; main-job first, then test.sh in the same root)
#     --root DIR   where to build the root (default: a new directory under ${TMPDIR:-/tmp}); --keep leaves it
#     --debs-cache DIR  keep debootstrap's and apt's downloaded .debs in DIR between runs (CI: the download is
#                  the slow part; the root itself is still made from nothing)
#     --ccache DIR  give the root's builds this ccache directory (CI: warm objects; the measured figure of
#                  docs/figures.md is without it)
#     --no-hosts   remove /etc/hosts from the root (a container without one): tests that resolve `localhost`
#                  fail then
#     --log DIR    write each command's output to DIR/<command>.log (default: beside the root)
# Prints one line per stage: its wall time, the load average before it, and the result; exit 0 when every
# command asked for exited 0.
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
commands=both root="" keep=0 debs_cache="" ccache_dir="" no_hosts=0 log=""
while [ $# -gt 0 ]; do
  case "$1" in
    --commands) commands=$2; shift 2 ;;
    --root) root=$2; shift 2 ;;
    --keep) keep=1; shift ;;
    --debs-cache) debs_cache=$2; shift 2 ;;
    --ccache) ccache_dir=$2; shift 2 ;;
    --no-hosts) no_hosts=1; shift ;;
    --log) log=$2; shift 2 ;;
    *) sed -n '2,22p' "$0" >&2; exit 2 ;;
  esac
done
case "$commands" in main | test | both) ;; *) echo "fresh-root-check: --commands main|test|both" >&2; exit 2 ;; esac
if [ "$(id -u)" -ne 0 ] || ! command -v debootstrap >/dev/null || ! command -v chroot >/dev/null; then
  echo "fresh-root-check: skipped: needs root, debootstrap and chroot" >&2
  exit 77
fi

# The archive this machine's apt uses (deb822 .sources or one-line .list), else Debian's own.
mirror=$(
  { grep -hs '^URIs:' /etc/apt/sources.list.d/*.sources | awk '{print $2}'
    grep -hsE '^deb ' /etc/apt/sources.list /etc/apt/sources.list.d/*.list | awk '{print $2}'; } |
    grep -v -- '-security' | head -1
) || true
mirror=${mirror:-http://deb.debian.org/debian}

[ -n "$root" ] || root=$(mktemp -d "${TMPDIR:-/tmp}/hh-fresh-root.XXXXXX")
mkdir -p "$root"
[ -z "$(ls -A "$root")" ] || { echo "fresh-root-check: $root is not empty" >&2; exit 2; }
log=${log:-$root.logs}
mkdir -p "$log"
mounted=()
cleanup() {
  local i
  for ((i = ${#mounted[@]} - 1; i >= 0; i--)); do umount -l "${mounted[i]}" 2>/dev/null || true; done
  if [ "$keep" -eq 0 ]; then rm -rf --one-file-system "$root"; else echo "fresh-root-check: root kept: $root" >&2; fi
}
trap cleanup EXIT
mount_in() { mkdir -p "$root$2"; mount "${@:3}" "$1" "$root$2"; mounted+=("$root$2"); }

status=0
stage() {  # stage NAME COMMAND...: runs and times one stage
  local name=$1 start rc load
  shift
  load=$(cut -d' ' -f1-3 /proc/loadavg)
  start=$EPOCHREALTIME
  rc=0
  "$@" >"$log/$name.log" 2>&1 || rc=$?
  printf 'fresh-root-check: %-12s %8.1f s  (load average before: %s)  %s\n' "$name" \
    "$(awk -v a="$EPOCHREALTIME" -v b="$start" 'BEGIN { print a - b }')" "$load" \
    "$([ $rc -eq 0 ] && echo ok || echo "FAILED (exit $rc; $log/$name.log)")"
  [ $rc -eq 0 ] || status=1
  return $rc
}

debootstrap_args=(--variant=minbase)
if [ -n "$debs_cache" ]; then
  mkdir -p "$debs_cache/debootstrap" "$debs_cache/apt"
  debootstrap_args+=(--cache-dir="$(cd "$debs_cache/debootstrap" && pwd)")
fi
stage debootstrap debootstrap "${debootstrap_args[@]}" bookworm "$root" "$mirror" || exit 1

# The root's apt uses the archive this machine's does (updates and security included), as a fresh install would.
rm -f "$root/etc/apt/sources.list"
for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources; do
  [ -f "$f" ] && cp "$f" "$root$f"
done
[ -s "$root/etc/apt/sources.list" ] || ls "$root"/etc/apt/sources.list.d/*.sources >/dev/null 2>&1 ||
  echo "deb $mirror bookworm main" >"$root/etc/apt/sources.list"
cp /etc/resolv.conf "$root/etc/resolv.conf"
if [ "$no_hosts" -eq 1 ]; then rm -f "$root/etc/hosts"; fi
echo "fresh-root-check: root $root (Debian $(cat "$root/etc/debian_version"), minbase, mirror $mirror);" \
  "/etc/hosts: $([ -f "$root/etc/hosts" ] && grep -c localhost "$root/etc/hosts" || echo absent) localhost lines" >&2

mount_in proc /proc -t proc
mount_in sysfs /sys -t sysfs
mount_in /dev /dev --rbind
mount_in tmpfs /dev/shm -t tmpfs
[ -z "$debs_cache" ] || mount_in "$(cd "$debs_cache/apt" && pwd)" /var/cache/apt/archives --bind
env_args=(HOME=/root PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin LANG=C.UTF-8 TERM=dumb)
if [ -n "$ccache_dir" ]; then
  mount_in "$(cd "$ccache_dir" && pwd)" /root/.ccache --bind
  env_args+=(CCACHE_DIR=/root/.ccache)
fi

# A clone, as the README's user has: HEAD of this repository (what is not committed is not in it).
[ -z "$(git -C "$src" status --porcelain --untracked-files=no)" ] ||
  echo "fresh-root-check: note: $src has uncommitted changes; the root gets HEAD only" >&2
stage clone git clone --quiet --no-hardlinks "$src" "$root/root/harness" || exit 1
echo "fresh-root-check: commit $(git -C "$root/root/harness" rev-parse --short HEAD)" >&2

in_root() { chroot "$root" /usr/bin/env -i "${env_args[@]}" /bin/bash -c "cd /root/harness && $1"; }
if [ "$commands" = main ] || [ "$commands" = both ]; then
  stage main-job in_root scripts/main-job.sh || true
  tail -n 6 "$log/main-job.log" | sed 's/^/  /' >&2
fi
if [ "$commands" = test ] || [ "$commands" = both ]; then
  stage test in_root scripts/test.sh || true
  grep -E '^[0-9]+% tests passed|\(Failed\)|\(Timeout\)|\*\*\*Failed|Not Run' "$log/test.log" | sed 's/^/  /' >&2 || true
fi
exit $status
