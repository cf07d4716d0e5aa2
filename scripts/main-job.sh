#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The README's main-job command: install what is missing, build, and run the validation campaign
# (scenarios/validation.toml) against the simulated cage and sensors (the `realistic` simulation profile:
# chips drawn from their datasheet tolerances, a cage that is not what its file says); prints the verdict and
# the path of the report.
# Exit code: 0 when the campaign completed and its report was written, whatever the verdict (a failed check is
# the campaign's finding, printed and in the report, not a failure of the job); otherwise harness run's.
#   scripts/main-job.sh [extra `harness run` options, e.g. --seed 7 or --sim-profile ideal]
set -euo pipefail
cd "$(dirname "$0")/.."
# ccache (when installed) keys objects on paths relative to the checkout, as scripts/test.sh does.
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD}
scripts/deps.sh main  # the compiler, CMake and the libraries the harness links: no test tools
# A first configure leaves out what the job does not run (tests, benchmarks, the Python module, the man pages),
# so it needs none of their packages; a tree already configured (by scripts/test.sh, or by hand) is kept as it is.
options=()
[ -f build/CMakeCache.txt ] ||
  options=(-DHARNESS_BUILD_TESTS=OFF -DHARNESS_BUILD_BENCH=OFF -DHARNESS_BUILD_PYTHON=OFF -DHARNESS_MAN_PAGES=OFF)
cmake -S . -B build "${options[@]}" >/dev/null
cmake --build build -j2 --target harness  # only the program the job runs
out="runs/$(date -u +%Y%m%dT%H%M%SZ)-validation"
status=0
build/bin/harness run scenarios/validation.toml --sim --out "$out" "$@" || status=$?
if [ "$status" -eq 5 ]; then
  echo "main-job: the campaign completed; a check failed its threshold (see $out/report.html)" >&2
  exit 0
fi
exit "$status"
