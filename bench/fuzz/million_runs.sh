#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Each libFuzzer target of fuzz/ for a million executions (issue 15: >= 1e6 each, 0 crashes), with the
# executions, seconds and peak memory of each. Slow on purpose: not part of CI (which runs each for 20 s,
# .ci/run). One target at a time by default (FUZZ_JOBS=1), so that the seconds are each target's own.
# Prints one line per target; exits non-zero on any finding. Results: docs/fault-matrix.md, "Fuzzing".
#   bench/fuzz/million_runs.sh [BUILD_DIR]      (default build-fuzz; .ci/run's build-asan works too)
set -euo pipefail
cd "$(dirname "$0")/../.."
FUZZ_RUNS=${FUZZ_RUNS:-1000000} FUZZ_JOBS=${FUZZ_JOBS:-1} exec fuzz/run.sh 0 "${1:-build-fuzz}"
