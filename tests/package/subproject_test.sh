#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The calibration library built by another project with add_subdirectory (tests/package/subproject), of the
# repository (ADD=repository) or of calib/ alone (ADD=calib), with the parent's BUILD_TYPE ("" for none, the
# case the harness's own Release default must not touch). Both variants build in the same directory with the
# same flags, so that with ccache the second costs little.
#   subproject_test.sh BUILD_DIR SOURCE_DIR ADD BUILD_TYPE
set -euo pipefail
work=$1/package-test/subproject
rm -rf "$work"
mkdir -p "$work"
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S "$2/tests/package/subproject" -B "$work" -DHARNESS_SOURCE_DIR="$2" -DADD="$3" -DCMAKE_BUILD_TYPE="$4" \
  "${launcher[@]}" >"$work/configure.log" 2>&1 || { cat "$work/configure.log"; exit 1; }
cmake --build "$work" -j2 >"$work/build.log" 2>&1 || { cat "$work/build.log"; exit 1; }
"$work/calibrate_dataset"
