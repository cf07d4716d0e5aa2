// SPDX-License-Identifier: MIT
// `harness characterize` with a magnetometer as the reference, against the simulated cage.
#include <regex>

#include <catch2/catch.hpp>

#include "common/errors.hpp"
#include "run_process.hpp"
#include "runner/magnetometer_reference.hpp"

using namespace hh;
using Catch::Matchers::Contains;
using hh::test::run_harness;
using hh::test::TempDir;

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

TEST_CASE("reference calibrations load from a plain Kc/bc file or a campaign's results.json",
          "[runner][characterize]") {
  TempDir dir;
  const auto plain =
      dir.write("ref.json", R"({"Kc": [[1.01, 0, 0], [0, 0.99, 0], [0, 0, 1]], "bc": [0.5, -0.25, 2]})");
  const auto a = runner::load_reference_calibration(plain, "rm3100");
  CHECK(a.Kc(0, 0) == 1.01);
  CHECK(a.bc.y() == -0.25);
  const auto results = dir.write("results.json", R"({"sensors": {"rm3100": {"calibration": {"vector":
      {"Kc": [[2, 0, 0], [0, 2, 0], [0, 0, 2]], "bc": [1, 2, 3]}}}}})");
  const auto b = runner::load_reference_calibration(results, "rm3100");
  CHECK(b.Kc(2, 2) == 2);
  CHECK_THAT(b.source, Contains("sensors.rm3100.calibration.vector"));
  CHECK_THROWS_WITH(runner::load_reference_calibration(results, "mmc5983"),
                    Contains("no sensor 'mmc5983' (has: rm3100)"));
  CHECK_THROWS_AS(runner::load_reference_calibration(
                      dir.write("bad.json", R"({"Kc": [[1, 0], [0, 1]], "bc": [0, 0, 0]})"), "rm3100"),
                  InputError);
  CHECK_THROWS_AS(
      runner::load_reference_calibration(
          dir.write("zero.json", R"({"Kc": [[0, 0, 0], [0, 0, 0], [0, 0, 0]], "bc": [0, 0, 0]})"), "rm3100"),
      InputError);
}
