#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The README's test command: install what is missing, configure, build, run every test.
#   scripts/test.sh [BUILD_DIR]      (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${1:-build}
# ccache (when installed) then keys objects on paths relative to the checkout: a fresh clone elsewhere reuses
# what an earlier build of the same sources compiled.
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD}
scripts/deps.sh test
# Everything on, whatever an earlier configure (scripts/main-job.sh's leaves these off) chose.
cmake -S . -B "$build_dir" -DHARNESS_BUILD_TESTS=ON -DHARNESS_BUILD_BENCH=ON -DHARNESS_BUILD_PYTHON=ON \
  -DHARNESS_MAN_PAGES=ON
cmake --build "$build_dir" -j2
ctest --test-dir "$build_dir" -j2 --output-on-failure --timeout 600
