#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Installs, with apt-get, every Debian 12 package the harness needs to build, test and run — only those
# missing. Run as root (or with sudo available). Safe to run again.
set -euo pipefail

packages=(
  g++ cmake make pkg-config ccache git
  libeigen3-dev libmodbus-dev libhidapi-dev libqhull-dev catch2 libgeographiclib-dev
  libcli11-dev libtomlplusplus-dev nlohmann-json3-dev libfast-float-dev libsqlite3-dev libfmt-dev
  libbenchmark-dev libssl-dev
  libre2-dev  # the scalar reference's pattern=: a linear-time matcher for an instrument's lines
  python3 python3-numpy python3-scipy mbpoll clang-format
  qhull-bin  # bench/calib: the bare `qhull FA` process that harness calibrate is timed against
  help2man pybind11-dev python3-dev python3-pandas dpkg-dev
  clang libclang-rt-14-dev
  libcpp-httplib-dev libjs-three  # the live view's server; the report's 3D view
  chromium chromium-driver poppler-utils  # browser tests of the live view and the report (pdftotext)
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "deps.sh: installing ${missing[*]}" >&2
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
