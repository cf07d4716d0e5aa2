// SPDX-License-Identifier: MIT
// The simulation profiles through the CLI: harness sensors read --sim and harness sim take --sim-profile (the
// profiles themselves: sim_profile_test.cpp).
#include <string>

#include <catch2/catch.hpp>

#include "run_process.hpp"

TEST_CASE("harness sensors read --sim and harness sim take --sim-profile", "[runner][sim][cli]") {
  const auto ok = hh::test::run_harness(
      {"sensors", "read", "--sim", "--sim-profile", "realistic", "--sensor", "mmc5983", "--samples", "2"});
  INFO(ok.err);
  CHECK(ok.exit_code == 0);
  CHECK(ok.out.find("profile realistic") != std::string::npos);
  const auto unknown =
      hh::test::run_harness({"sensors", "read", "--sim", "--sim-profile", "gentle", "--sensor", "rm3100"});
  CHECK(unknown.exit_code == 2);
  CHECK(unknown.err.find("no such simulation profile") != std::string::npos);
  const auto both =
      hh::test::run_harness({"sensors", "read", "--sim", "--sim-profile", "ideal", "--sim-config",
                             std::string(HARNESS_SOURCE_DIR) + "/scenarios/sim/ideal.toml", "--sensor", "rm3100"});
  CHECK(both.exit_code == 2);
  const auto sim = hh::test::run_harness({"sim", "--sim-profile", "gentle"});
  CHECK(sim.exit_code == 2);
  CHECK(sim.err.find("no such simulation profile") != std::string::npos);
}
