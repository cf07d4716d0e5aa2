#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The defect AddressSanitizer found in a test itself (issue 15): tests/sensors/i2c_dev_test.cpp read the fake's
# state after ~I2cDevBus had freed it (fixed in 7ce2bfc: close() also records into the test's own variable).
# Builds that one test file under ASan, as it is and with the fix's line reverted, links it against the
# libraries of a Release build (the read after free is in the test's code; ASan's allocator sees every free,
# instrumented or not), and runs the case. The Release build needs test_sensors built (for its flags and objects).
#
# Usage: bench/safety/i2c_dev_asan.sh BUILD_DIR
# Prints one line for each variant; exit 0 when the reverted test fails under ASan and the fixed one passes.
set -uo pipefail

build="$(cd "${1:?usage: $0 BUILD_DIR}" && pwd)"
src="$(sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' "$build/CMakeCache.txt")"
dir="$build/tests/sensors/CMakeFiles/test_sensors.dir"
main_dir="$build/tests/CMakeFiles/hh_test_main.dir"
name="i2c-dev: a register read is one ioctl with a write and a read message"
[[ -f $dir/flags.make && -f $main_dir/catch_main.cpp.o ]] || { echo "build test_sensors in $build first" >&2; exit 2; }
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT

flag() { sed -n "s/^CXX_$1 = //p" "$dir/flags.make"; }
# The libraries as test_sensors links them (everything after its objects and -o).
libs="$(tr ' ' '\n' <"$dir/link.txt" | grep -E '\.(a|so[.0-9]*)$|^-l' | sed "s|^\.\./\.\./|$build/|" | tr '\n' ' ')"

one() {  # label file
  local obj="$scratch/$1.o" bin="$scratch/$1" out rc
  # shellcheck disable=SC2046  # the flags are words
  if ! c++ $(flag DEFINES) $(flag INCLUDES) -iquote "$src/tests/sensors" -std=c++20 -O1 -g -fsanitize=address -fno-omit-frame-pointer \
    -c "$2" -o "$obj" 2>"$scratch/$1.err"; then
    echo "$1: BUILD FAILED: $(head -1 "$scratch/$1.err")"
    return 1
  fi
  # shellcheck disable=SC2086
  c++ -fsanitize=address "$obj" "$main_dir/catch_main.cpp.o" "$main_dir/run_process.cpp.o" $libs -o "$bin" ||
    { echo "$1: LINK FAILED"; return 1; }
  out="$(cd "$scratch" && ASAN_OPTIONS=detect_leaks=0 "$bin" -r compact "$name" 2>&1)"
  rc=$?
  if [[ $rc == 0 ]]; then
    echo "$1: PASS"
  else
    echo "$1: FAIL exit $rc: $(grep -m1 -oE 'AddressSanitizer: [a-z-]+|failed:.*' <<<"$out")," \
      "$(grep -m1 -oE '(READ|WRITE) of size [0-9]+' <<<"$out")" \
      "at tests/sensors/i2c_dev_test.cpp:$(grep -m1 -oE 'i2c_dev_test_before\.cpp:[0-9]+' <<<"$out" | cut -d: -f2)"
  fi
}

sed 's/CHECK(closed_fd == 7);/CHECK(fake->closed == 7);  \/\/ before 7ce2bfc/' "$src/tests/sensors/i2c_dev_test.cpp" \
  >"$scratch/i2c_dev_test_before.cpp"
grep -q 'before 7ce2bfc' "$scratch/i2c_dev_test_before.cpp" || { echo "the fixed line is not in the test" >&2; exit 2; }
cp "$src/tests/sensors/i2c_dev_test.cpp" "$scratch/i2c_dev_test_after.cpp"
# The copies include their neighbours by the test folder's include path, as the original does.
before="$(one before "$scratch/i2c_dev_test_before.cpp")"
after="$(one after "$scratch/i2c_dev_test_after.cpp")"
echo "$before"
echo "$after"
[[ $before == "before: FAIL"* && $after == "after: PASS" ]]
