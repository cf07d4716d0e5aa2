// SPDX-License-Identifier: MIT
// One process per run directory: the lock itself (a second `harness run --resume` refused while the first still
// runs: run_lock_cli_test.cpp).
#include "runner/run_lock.hpp"

#include <catch2/catch.hpp>

#include "common/errors.hpp"
#include "run_process.hpp"

using Catch::Matchers::Contains;
using hh::test::TempDir;

TEST_CASE("a run directory is locked by one holder at a time", "[runner][lock]") {
  TempDir dir;
  {
    hh::runner::RunLock first;
    first.acquire(dir.path());
    CHECK(first.held());
    hh::runner::RunLock second;
    CHECK_THROWS_WITH(second.acquire(dir.path()), Contains(dir.path()) && Contains("another harness process"));
    CHECK_THROWS_AS(second.acquire(dir.path()), hh::InputError);
    CHECK_FALSE(second.held());
  }
  hh::runner::RunLock after;  // released with its holder
  CHECK_NOTHROW(after.acquire(dir.path()));
  hh::runner::RunLock missing;
  missing.acquire(dir.path() + "/nowhere");
  CHECK_FALSE(missing.held());
}
