#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The sanitizer and fuzzing stages, in order (meant for .ci/run once measured within its budget):
#   1. AddressSanitizer + UndefinedBehaviorSanitizer (float-cast-overflow added) with clang at -O1: every test
#      program and the harness binary the CLI tests start, then the whole test suite but the Monte-Carlo
#      figures (tagged [monte-carlo]/named *monte_carlo*: the same code the other tests run, 20-50x slower
#      under ASan) and docs_examples (shell, no new code paths); the same build holds the libFuzzer targets;
#   2. the libFuzzer targets, FUZZ_SECONDS (20) each, 0 findings (fuzz/run.sh);
#   3. ThreadSanitizer over the threaded parts only (test_threads: the CSV reader's two halves, the hull halves
#      and calibrate's concurrent hull, the simulated cage's server thread against the driver), GCC -O1.
set -euo pipefail
cd "$(dirname "$0")/.."
stage() { echo "== sanitize: $1 ($(( SECONDS / 60 )) min $(( SECONDS % 60 )) s so far)" >&2; }
scripts/deps.sh

stage "ASan + UBSan build (clang -O1)"
asan=build-asan
cmake -S . -B "$asan" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" -DHARNESS_SANITIZE=address -DHARNESS_FUZZ=ON \
  -DHARNESS_BUILD_BENCH=OFF >/dev/null
cmake --build "$asan" -j2
stage "ASan + UBSan tests"
# halt_on_error: a report fails the test that caused it; detect_leaks: a leak is a finding too.
ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  ctest --test-dir "$asan" -j2 --output-on-failure --timeout 900 -E 'monte.carlo|Monte Carlo|docs_examples'

stage "fuzzing"
fuzz/run.sh "${FUZZ_SECONDS:-20}" "$asan"

stage "ThreadSanitizer (threaded parts)"
tsan=build-tsan
cmake -S . -B "$tsan" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DHARNESS_SANITIZE=thread -DHARNESS_BUILD_BENCH=OFF >/dev/null
cmake --build "$tsan" -j2 --target test_threads
TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 ctest --test-dir "$tsan" -j2 --output-on-failure --timeout 600
stage "done"
