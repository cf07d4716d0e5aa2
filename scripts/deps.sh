#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Installs, with apt-get, the Debian 12 packages of one or more purposes — only those missing. Run as root (or
# with sudo available). Safe to run again.
#   scripts/deps.sh [main|test|sanitize|all ...]      (default: all)
#     main      build and run the harness (the README's main job, scripts/main-job.sh)
#     test      main + what the tests, the benchmarks' scripts and the packaging add (scripts/test.sh)
#     sanitize  test + clang and the libFuzzer runtime (scripts/sanitize.sh)
#     all       every group (.ci/run)
#   scripts/deps.sh --list GROUP   prints the packages of GROUP (with the groups it includes), one a line,
#                                  installing nothing (scripts/check-test-tools.py reads it)
# Every external program a test or script calls is in the test group: scripts/check-test-tools.py (ctest
# `test_tools_in_deps`) checks it, and scripts/fresh-root-check.sh runs the README's commands in a fresh
# Debian 12 root to show it.
set -euo pipefail

# What `cmake --build build --target harness` needs, and what the harness needs at run time.
main=(
  g++ cmake make pkg-config ccache git
  libeigen3-dev libmodbus-dev libhidapi-dev libqhull-dev libgeographiclib-dev
  libcli11-dev libtomlplusplus-dev nlohmann-json3-dev libfast-float-dev libsqlite3-dev libfmt-dev
  libssl-dev          # SHA-256 of input files (libcrypto)
  libcpp-httplib-dev  # the live view's server
  libjs-three         # the report's 3D view
  libre2-dev          # the scalar reference's pattern matcher (a linear-time regex)
)
# What the tests add: the test framework, the benchmarks, the Python module and its tests, the man pages, the
# package tests, the browser tests, and every program a test or a bench script runs.
test=(
  catch2 libbenchmark-dev
  python3 python3-numpy python3-scipy python3-pandas python3-dev pybind11-dev
  python3-sgp4        # tests/scenarios/independent: SGP4 against python-sgp4 (Vallado's verification TLEs)
  mbpoll              # the simulated cage against an independent Modbus client
  clang-format        # the formatting check of .ci/run
  clang-tidy          # scripts/tidy.sh (.ci/run's clang-tidy stage, .clang-tidy's checks)
  qhull-bin           # bench/calib: the bare `qhull FA` process that harness calibrate is timed against
  help2man            # man pages from --help
  man-db              # package_man_pages_and_completion renders every page with `man -l`
  dpkg-dev file       # package_deb: cpack's DEB generator runs dpkg-shlibdeps and `file` on every file
  binutils            # package_deb: objdump; the C export test: nm
  time                # bench/calib/whole_process.py: /usr/bin/time -f %M (peak memory)
  debootstrap         # scripts/fresh-root-check.sh (.ci/run): the README's commands in a fresh Debian 12 root
  chromium chromium-driver poppler-utils  # browser tests of the live view and the report (pdftotext, pdfinfo)
)
# What the sanitizer and fuzzing stages add.
sanitize=(
  clang libclang-rt-14-dev  # clang++ with ASan, UBSan and libFuzzer's runtime
)

packages_of() {
  case "$1" in
    main) printf '%s\n' "${main[@]}" ;;
    test) packages_of main; printf '%s\n' "${test[@]}" ;;
    sanitize | all) packages_of test; printf '%s\n' "${sanitize[@]}" ;;
    *) echo "deps.sh: unknown group '$1' (main, test, sanitize, all)" >&2; return 2 ;;
  esac
}

if [ "${1:-}" = --list ]; then
  [ $# -eq 2 ] || { echo "usage: deps.sh --list GROUP" >&2; exit 2; }
  packages_of "$2"
  exit 0
fi
[ $# -gt 0 ] || set -- all
wanted=()
for group in "$@"; do
  list=$(packages_of "$group") || exit 2
  mapfile -t -O "${#wanted[@]}" wanted <<<"$list"
done

missing=()
for p in $(printf '%s\n' "${wanted[@]}" | sort -u); do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "deps.sh ($*): installing ${missing[*]}" >&2
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "deps.sh: not root and no sudo: install ${missing[*]}" >&2; exit 1; }
  sudo_cmd=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
# A fresh machine may have no package lists yet; an old list may name versions gone from the mirror.
if ! "${sudo_cmd[@]}" apt-get install -y --no-install-recommends "${missing[@]}"; then
  "${sudo_cmd[@]}" apt-get update
  "${sudo_cmd[@]}" apt-get install -y --no-install-recommends "${missing[@]}"
fi
