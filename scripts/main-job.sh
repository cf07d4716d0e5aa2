#!/usr/bin/env bash
# The README's main-job command: install what is missing, build, and run the validation campaign
# (scenarios/validation.toml) against the simulated cage and sensors; prints the path of the report.
# Exit code: harness run's (0, or 5 when a check failed).
#   scripts/main-job.sh [extra `harness run` options, e.g. --seed 7]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
cmake -S . -B build >/dev/null
cmake --build build -j2 --target harness
out="runs/$(date -u +%Y%m%dT%H%M%SZ)-validation"
exec build/bin/harness run scenarios/validation.toml --sim --out "$out" "$@"
