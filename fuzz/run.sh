#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Builds the libFuzzer targets (clang++, ASan + UBSan) in their own build directory and runs each for a bounded
# time. A crash, a sanitizer report, a leak or a timeout fails the script and leaves the input that caused it
# in BUILD_DIR/findings/TARGET/ (replay: BUILD_DIR/bin/TARGET FILE).
#   fuzz/run.sh [SECONDS_PER_TARGET] [BUILD_DIR]     (defaults: 20, build-fuzz)
#   FUZZ_TARGETS="fuzz_scenario fuzz_samples_csv" fuzz/run.sh 60
#   FUZZ_RUNS=1000000 fuzz/run.sh 0                  (a number of executions instead of a time; bench/)
#   FUZZ_JOBS=2: targets run side by side (default 2, the CI machine's cores; each target is one process)
#   FUZZ_MAX_SECONDS=S: with FUZZ_RUNS, stop a target after S seconds all the same (its count then says so)
#   FUZZ_EXCLUDE="fuzz_NAME ...": leave these targets out
#   FUZZ_NO_BUILD=1: run what BUILD_DIR holds (built already, e.g. by scripts/sanitize.sh)
# The targets are every harness_add_fuzzer(fuzz_NAME ...) of fuzz/CMakeLists.txt; NAME's seeds are
# fuzz/corpus/NAME/ (and the example files listed below).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-20}
build_dir=${2:-build-fuzz}
jobs=${FUZZ_JOBS:-2}
all_targets=$(grep -o 'harness_add_fuzzer(fuzz_[A-Za-z0-9_]*' fuzz/CMakeLists.txt | sed 's/.*(//')
targets=${FUZZ_TARGETS:-$all_targets}
# FUZZ_EXCLUDE="fuzz_a fuzz_b": targets not run (e.g. one with a known, open finding).
for t in ${FUZZ_EXCLUDE:-}; do targets=$(echo "$targets" | tr ' ' '\n' | grep -vx "$t" || true); done

# A build directory configured already (.ci/run's ASan build, which also holds the tests) is used as it is.
if [ ! -f "$build_dir/CMakeCache.txt" ]; then
  cmake -S . -B "$build_dir" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" -DHARNESS_FUZZ=ON -DHARNESS_BUILD_TESTS=OFF \
    -DHARNESS_BUILD_BENCH=OFF -DHARNESS_BUILD_PYTHON=OFF -DHARNESS_MAN_PAGES=OFF >/dev/null
fi
grep -q '^HARNESS_FUZZ:BOOL=ON' "$build_dir/CMakeCache.txt" || { echo "fuzz/run.sh: $build_dir is not a HARNESS_FUZZ build" >&2; exit 2; }
# shellcheck disable=SC2086
[ -n "${FUZZ_NO_BUILD:-}" ] || cmake --build "$build_dir" -j2 --target $targets

# Extra seeds: the example files of the tree (read only: new inputs go to the working corpus).
declare -A seeds=(
  [fuzz_scenario]="scenarios"
  [fuzz_cage_config]="cage/examples"
  [fuzz_sim_config]="scenarios/sim"
)

# The time one input may take (-timeout, s): 10 s unless a target's work is linear in its input and small.
declare -A timeouts=(
  [fuzz_scalar_line]=2  # RE2 and the line grammar: any pattern, any line, linear time
)

# One target; its log in BUILD_DIR/TARGET.log, its findings in BUILD_DIR/findings/TARGET/.
fuzz_one() {
  local t=$1 name=${1#fuzz_}
  local work="$build_dir/corpus/$name" findings="$build_dir/findings/$t" log="$build_dir/$t.log"
  mkdir -p "$work" "$findings"
  local limit=(-max_total_time="$seconds")
  [ -n "${FUZZ_RUNS:-}" ] && limit=(-runs="$FUZZ_RUNS")
  [ -n "${FUZZ_RUNS:-}" ] && [ -n "${FUZZ_MAX_SECONDS:-}" ] && limit+=(-max_total_time="$FUZZ_MAX_SECONDS")
  local corpora=("$work")
  [ -d "fuzz/corpus/$name" ] && corpora+=("fuzz/corpus/$name")
  # shellcheck disable=SC2206
  [ -n "${seeds[$t]:-}" ] && corpora+=(${seeds[$t]})
  local start=$SECONDS
  # -timeout: one input taking longer than 10 s (the target's own limit above) is a hang. -rss_limit_mb: a reader that tries to hold the
  # whole of a hostile input many times over is a finding too.
  if ! "$build_dir/bin/$t" "${limit[@]}" -timeout="${timeouts[$t]:-10}" -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
      -artifact_prefix="$findings/" "${corpora[@]}" >"$log" 2>&1; then
    echo "fuzz/run.sh: $t FAILED; input in $findings/, log $log" >&2
    tail -40 "$log" >&2
    return 1
  fi
  local runs
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  echo "fuzz/run.sh: $t: ${runs:-?} executions in $(( SECONDS - start )) s, $(sed -n 's/^stat::peak_rss_mb: *//p' "$log") MB peak, 0 findings" >&2
}

status=0
running=0
for t in $targets; do
  if [ "$running" -ge "$jobs" ]; then
    wait -n || status=1
    running=$(( running - 1 ))
  fi
  fuzz_one "$t" &
  running=$(( running + 1 ))
done
while [ "$running" -gt 0 ]; do
  wait -n || status=1
  running=$(( running - 1 ))
done
exit $status
