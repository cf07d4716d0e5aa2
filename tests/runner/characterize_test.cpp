// SPDX-License-Identifier: MIT
// `harness characterize` with a magnetometer as the reference, against the simulated cage.
#include <regex>

#include <catch2/catch.hpp>

#include "run_process.hpp"

using namespace hh;
using Catch::Matchers::Contains;
using hh::test::run_harness;

namespace {
std::string source(const std::string& rel) { return std::string(HARNESS_SOURCE_DIR) + "/" + rel; }
}  // namespace

TEST_CASE("characterize with a simulated RM3100 recovers the simulated coil matrix and ambient",
          "[runner][characterize]") {
  const auto r = run_harness({"characterize", "--cage", source("cage/examples/sim.toml"), "--reference", "rm3100",
                              "--sim", "--reference-calibration", "truth"});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.out, Contains("RM3100 at 0x20") && Contains("calibrated by the simulator's truth"));
  std::smatch m;
  REQUIRE(std::regex_search(
      r.out, m, std::regex(R"(largest matrix error ([0-9.]+) µT/A, largest ambient error ([0-9.]+) µT)")));
  // 20 samples of 15 nT noise per point, 21 points: the matrix to ~1e-3 µT/A, the ambient to ~1e-3 µT (1σ as
  // printed); the bound is 6σ.
  CHECK(std::stod(m[1]) < 6e-3);
  CHECK(std::stod(m[2]) < 6e-3);
}

TEST_CASE("a magnetometer reference needs an independent calibration", "[runner][characterize]") {
  const std::string cage = source("cage/examples/sim.toml");
  auto r = run_harness({"characterize", "--cage", cage, "--reference", "mmc5983", "--sim"});
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("needs its calibration in the cage frame"));
  r = run_harness({"characterize", "--cage", cage, "--reference", "rm3100", "--reference-calibration", "truth"});
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("only a simulated sensor (--sim) has a known truth"));
  r = run_harness({"characterize", "--cage", cage, "--reference", "hmc5883"});
  CHECK(r.exit_code == 2);
}
