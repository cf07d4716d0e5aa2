#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Builds the libFuzzer targets (clang++, ASan + UBSan) in their own build directory and runs each for a bounded
# time. A crash, a sanitizer report, a leak or a timeout fails the script and leaves the input that caused it
# in BUILD_DIR/findings/TARGET/ (replay: BUILD_DIR/bin/TARGET FILE).
#   fuzz/run.sh [SECONDS_PER_TARGET] [BUILD_DIR]     (defaults: 20, build-fuzz)
#   FUZZ_TARGETS="fuzz_scenario fuzz_samples_csv" fuzz/run.sh 60
#   FUZZ_RUNS=1000000 fuzz/run.sh 0                  (a number of executions instead of a time; bench/)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-20}
build_dir=${2:-build-fuzz}
targets=${FUZZ_TARGETS:-fuzz_samples_csv fuzz_scenario fuzz_cage_config fuzz_sim_config fuzz_mcp2221_reports fuzz_modbus_server}

# A build directory configured already (.ci/run's ASan build, which also holds the tests) is used as it is.
if [ ! -f "$build_dir/CMakeCache.txt" ]; then
  cmake -S . -B "$build_dir" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" -DHARNESS_FUZZ=ON -DHARNESS_BUILD_TESTS=OFF \
    -DHARNESS_BUILD_BENCH=OFF >/dev/null
fi
grep -q '^HARNESS_FUZZ:BOOL=ON' "$build_dir/CMakeCache.txt" || { echo "fuzz/run.sh: $build_dir is not a HARNESS_FUZZ build" >&2; exit 2; }
# shellcheck disable=SC2086
cmake --build "$build_dir" -j2 --target $targets

# Extra seeds: the example files of the tree (read only: new inputs go to the working corpus).
declare -A seeds=(
  [fuzz_samples_csv]=""
  [fuzz_scenario]="scenarios"
  [fuzz_cage_config]="cage/examples"
  [fuzz_sim_config]="scenarios/sim"
  [fuzz_mcp2221_reports]=""
  [fuzz_modbus_server]=""
)
status=0
for t in $targets; do
  name=${t#fuzz_}
  work="$build_dir/corpus/$name"
  findings="$build_dir/findings/$t"
  mkdir -p "$work" "$findings"
  limit=(-max_total_time="$seconds")
  [ -n "${FUZZ_RUNS:-}" ] && limit=(-runs="$FUZZ_RUNS")
  # -timeout: one input taking longer than 10 s is a hang. -rss_limit_mb: a reader that tries to hold the
  # whole of a hostile input many times over is a finding too.
  echo "fuzz/run.sh: $t (${FUZZ_RUNS:+$FUZZ_RUNS runs}${FUZZ_RUNS:-$seconds s})" >&2
  if ! "$build_dir/bin/$t" "${limit[@]}" -timeout=10 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
      -artifact_prefix="$findings/" "$work" "fuzz/corpus/$name" ${seeds[$t]} 2>"$build_dir/$t.log"; then
    echo "fuzz/run.sh: $t FAILED; input in $findings/, log $build_dir/$t.log" >&2
    tail -40 "$build_dir/$t.log" >&2
    status=1
  else
    grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$build_dir/$t.log" | tr '\n' ' ' >&2
    echo >&2
  fi
done
exit $status
