#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Each libFuzzer target of fuzz/ for a million executions (issue 15: >= 1e6 each, 0 crashes), with the
# executions per second and peak memory libFuzzer reports. Slow on purpose: not part of CI (which runs each
# for 20 s, .ci/run). Prints one line per target; exits non-zero on any finding.
#   bench/fuzz/million_runs.sh [BUILD_DIR]      (default build-fuzz)
set -euo pipefail
cd "$(dirname "$0")/../.."
FUZZ_RUNS=${FUZZ_RUNS:-1000000} exec fuzz/run.sh 0 "${1:-build-fuzz}"
