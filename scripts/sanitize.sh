#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The sanitizer and fuzzing stages of .ci/run, in order (docs/fault-matrix.md, "CI", says what is run, what is
# left out and why, and what it costs):
#   1. AddressSanitizer + UndefinedBehaviorSanitizer (float-cast-overflow added: GCC's `undefined` leaves it
#      out) with clang -O1 -gline-tables-only: the harness binary the CLI tests start, the test programs of
#      SANITIZE_TESTS (all, the default: every test program) and the libFuzzer targets, all in one tree (every
#      library instrumented once); then those programs' tests but those of SANITIZE_EXCLUDE;
#   2. every libFuzzer target for FUZZ_SECONDS (20) each, two at a time, 0 findings (fuzz/run.sh);
#   3. ThreadSanitizer (GCC -O1) over the threaded parts only: test_threads (the CSV reader's two halves, the
#      hull halves and calibrate's concurrent hull, the simulated cage's server thread against the driver, the
#      stop request, the live view's feed, server and publisher).
# Each stage prints its wall and CPU (user + sys) seconds; on an idle 2-core machine the wall time of a
# parallel stage is about CPU / 2.
#   scripts/sanitize.sh      SANITIZE_TESTS="test_calib test_store" scripts/sanitize.sh
#   SANITIZE_TESTS=none: no test program under ASan, the fuzz targets only
#   HARNESS_TIME_FACTOR=F: the tests' wall-time bounds x F (default 8 under ASan, 4 under TSan; see below)
set -euo pipefail
cd "$(dirname "$0")/.."
# `times` in this shell (not in a $(...) subshell, which has no children of its own): the children's user + sys.
times_file=$(mktemp)
trap 'rm -f "$times_file"' EXIT
cpu_s() { awk 'END { split($1, u, /[ms]/); split($2, s, /[ms]/); printf "%d", u[1]*60 + u[2] + s[1]*60 + s[2] }' "$times_file"; }
stage_start=$SECONDS stage_cpu=0 stage_name="" failed=""
stage() {
  local cpu
  times >"$times_file"
  cpu=$(cpu_s)
  [ -n "$stage_name" ] && echo "== sanitize: $stage_name took $(( SECONDS - stage_start )) s wall, $(( cpu - stage_cpu )) s CPU" >&2
  stage_start=$SECONDS stage_cpu=$cpu stage_name=$1
  [ "$1" = done ] || echo "== sanitize: $1 ($(( SECONDS / 60 )) min $(( SECONDS % 60 )) s so far)" >&2
}
[ -n "${SANITIZE_SKIP_DEPS:-}" ] || scripts/deps.sh sanitize
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD}
# Debug line tables name the build directory; without this ccache keys every object on it, and a fresh clone
# (CI) recompiles both sanitizer trees from nothing (measured: the ASan build 375 s of 14.6 min).
export CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-1}

# The test programs built and run under ASan + UBSan: all of them (every harness_add_test and harness_add_cli_test
# of tests/ but the TSan program test_threads), or a list.
tests=${SANITIZE_TESTS:-all}
[ "$tests" = none ] && tests=""
[ "$tests" = all ] && tests=$(grep -hoE '^ *harness_add_(cli_)?test\(test_[A-Za-z0-9_]*' tests/CMakeLists.txt tests/*/CMakeLists.txt |
  sed 's/.*(//' | grep -vx test_threads | tr '\n' ' ')
# Test names left out (ctest -E), each named with its reason in docs/fault-matrix.md, "CI": the Monte-Carlo
# figure tests (hundreds of seeded fits or campaigns each, 20-60x slower under ASan, through code the other tests
# run), the packaging and Python tests (a second install or build, Python's own code), the browser tests
# (chromium's time; the live server's code runs under ASan in test_live), and the programs not built here.
exclude=${SANITIZE_EXCLUDE:-'_NOT_BUILT|^package_|^python_|^docs_examples$|^calib_matches_numpy|_browser|Monte-Carlo|Monte Carlo|over [0-9]+ (draws|seeds|seeded campaigns|random references)|in twelve campaigns|in most seeds|in at least 99 % of data sets'}
fuzzers=$(grep -o 'harness_add_fuzzer(fuzz_[A-Za-z0-9_]*' fuzz/CMakeLists.txt | sed 's/.*(//')

stage "ASan + UBSan build (clang -O1)"
# The trees are the presets of CMakePresets.json (the flags are written there once).
asan=build-asan
cmake --preset asan >/dev/null
# shellcheck disable=SC2086
if [ -n "$tests" ]; then
  if [ "${SANITIZE_TESTS:-all}" = all ]; then
    cmake --build "$asan" -j2  # everything configured: the libraries, harness, the test programs, the fuzz targets
  else
    cmake --build "$asan" -j2 --target harness $tests $fuzzers
  fi
  stage "ASan + UBSan tests"
  # halt_on_error: a report fails the test that caused it; detect_leaks: a leak is a finding too.
  # HARNESS_TIME_FACTOR: the wall-time bounds of the tests (tests/run_process.hpp) x 8 here. Measured on this
  # tree: the campaign loop runs about 2x slower than Release, the report's Monte-Carlo budget (Eigen at -O1,
  # with libFuzzer's coverage instrumentation) about 60x; a bound must still catch a hang, not a slow machine.
  # The slowest cases (whole campaigns analysed and reported: 40-330 s each here, SANITIZE_SLOW) run first, two
  # at a time, then the rest, so that no long one is left alone at the end: ctest 3.25 keeps no cost data for
  # test names with spaces, and otherwise runs them in the order they are declared (test_runner's late).
  slow=${SANITIZE_SLOW:-'^realistic: a check that passes where the truth fails|^harsh: the run completes|^a run killed with SIGKILL resumes|^realistic: temperature coefficients from interleaved|^read-backs that resolve finer|^verdicts follow the thresholds|^the smoke scenario in --sim|^a cage 0.5 % off|^results.json schema 2|^a stated cage uncertainty gives'}
  export ASAN_OPTIONS=halt_on_error=1:detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
  export HARNESS_TIME_FACTOR=${HARNESS_TIME_FACTOR:-8}
  ctest --test-dir "$asan" -j2 --output-on-failure --timeout 900 -R "$slow" -E "$exclude" || failed+=" ASan-tests"
  ctest --test-dir "$asan" -j2 --output-on-failure --timeout 900 -E "$exclude|$slow" || failed+=" ASan-tests"
  unset ASAN_OPTIONS UBSAN_OPTIONS HARNESS_TIME_FACTOR
else
  cmake --build "$asan" -j2 --target $fuzzers  # SANITIZE_TESTS=none: the fuzz targets only
fi

stage "fuzzing"
FUZZ_NO_BUILD=1 fuzz/run.sh "${FUZZ_SECONDS:-20}" "$asan" || failed+=" fuzzing"

stage "ThreadSanitizer (threaded parts)"
tsan=build-tsan
cmake --preset tsan >/dev/null
cmake --build "$tsan" -j2 --target test_threads
# HARNESS_TIME_FACTOR 4: TSan's documented slowdown is 5-15x on the instrumented code, most of which here waits.
# The suppressions: races inside Debian's uninstrumented cpp-httplib (the file says why).
TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/scripts/tsan-suppressions.txt \
  HARNESS_TIME_FACTOR=${HARNESS_TIME_FACTOR:-4} \
  ctest --test-dir "$tsan" -j2 --output-on-failure --timeout 600 || failed+=" TSan-tests"
stage "done"
# A failed stage does not stop the later ones; the script fails at the end when any failed.
[ -z "$failed" ] || { echo "== sanitize: failed:$failed" >&2; exit 1; }
