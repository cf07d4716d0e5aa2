// SPDX-License-Identifier: MIT
// Every test program's main: Catch2's, with the cage lock directory made private to this process (and the
// harness processes it starts). ctest runs test cases in parallel, and a simulated serial line is a pseudo-
// terminal whose number the kernel hands out again once it is closed: a test that holds the lock of
// rtu:/dev/pts/1 while its line is away would otherwise refuse another test's new /dev/pts/1 (one process per
// cage). Tests of the lock itself still share one directory among the processes of one test case.
#define CATCH_CONFIG_RUNNER
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

#include <catch2/catch.hpp>

int main(int argc, char* argv[]) {
  std::string lock_dir;
  if (const char* given = std::getenv("HARNESS_LOCK_DIR"); !given || !*given) {
    std::string pattern = (std::filesystem::temp_directory_path() / "hh-test-locks.XXXXXX").string();
    if (::mkdtemp(pattern.data())) {
      lock_dir = pattern;
      ::setenv("HARNESS_LOCK_DIR", lock_dir.c_str(), 1);
    }
  }
  const int result = Catch::Session().run(argc, argv);
  if (!lock_dir.empty()) {
    std::error_code ignored;
    std::filesystem::remove_all(lock_dir, ignored);
  }
  return result;
}
