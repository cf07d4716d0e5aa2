// SPDX-License-Identifier: MIT
// One process per run directory, through the CLI: a second `harness run --resume` is refused while the first
// still runs (the lock itself: run_lock_test.cpp).
#include <csignal>
#include <thread>

#include <catch2/catch.hpp>

#include "run_process.hpp"
#include "store/run_store.hpp"

using Catch::Matchers::Contains;
using hh::test::BackgroundProcess;
using hh::test::TempDir;

TEST_CASE("a second harness run --resume of a running campaign is refused with exit 2", "[runner][cli][lock]") {
  TempDir dir;
  const std::string scenario = dir.write("long.toml", R"(
[campaign]
name = "long"
sample_rate_Hz = 10
[campaign.defaults]
settle_s = 0.3
dwell_s = 0.2
samples = 2
[campaign.sensors.rm3100]
[[step]]
kind = "sphere_sweep"
directions = 3000
magnitude_uT = 50
)");
  const std::string run = dir.path() + "/run";
  BackgroundProcess first({HARNESS_BIN_PATH, "run", scenario, "--sim", "--out", run, "--quiet"});
  bool started = false;
  for (int i = 0; i < 2000 && !started; ++i) {
    try {
      started = hh::store::RunStore::open(run).committed_setpoints() > 0;
    } catch (const std::exception&) {
    }
    if (!started) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  REQUIRE(started);
  const auto second = hh::test::run_harness({"run", "--resume", run});
  INFO(second.out << second.err);
  CHECK(second.exit_code == 2);
  CHECK_THAT(second.err, Contains("another harness process is running this campaign"));
  first.signal(SIGTERM);
  const auto ended = first.finish();
  CHECK(ended.exit_code == 128 + SIGTERM);
  CHECK(ended.term_signal == 0);  // handled: the safe stop ran, then the exit
}
