// SPDX-License-Identifier: MIT
// `harness characterize --sim-profile NAME`: the compiled-in profile's cage is the simulator's truth, for the
// ideal reference, a simulated magnetometer and a simulated scalar reference alike.
#include <regex>

#include <catch2/catch.hpp>

#include "run_process.hpp"

using Catch::Matchers::Contains;
using hh::test::run_harness;

namespace {

std::string source(const std::string& rel) { return std::string(HARNESS_SOURCE_DIR) + "/" + rel; }

// The fitted coil matrix's first row as printed ("coil matrix (µT/A) ± 1σ:" then three rows).
std::string first_matrix_row(const std::string& out) {
  std::smatch m;
  REQUIRE(std::regex_search(out, m, std::regex(R"(coil matrix \(µT/A\)[^\n]*\n([^\n]*)\n)")));
  return m[1];
}

double largest_matrix_error(const std::string& out) {
  std::smatch m;
  REQUIRE(std::regex_search(out, m, std::regex(R"(largest matrix error ([0-9.]+) µT/A)")));
  return std::stod(m[1]);
}

}  // namespace

TEST_CASE("characterize --sim-profile takes the named profile's cage as the simulator's truth",
          "[runner][characterize][sim]") {
  const std::string cage = source("cage/examples/sim.toml");
  const auto ideal =
      run_harness({"characterize", "--cage", cage, "--reference", "sim", "--sim-profile", "ideal", "--seed", "3"});
  const auto harsh =
      run_harness({"characterize", "--cage", cage, "--reference", "sim", "--sim-profile", "harsh", "--seed", "3"});
  const auto plain = run_harness({"characterize", "--cage", cage, "--reference", "sim", "--seed", "3"});
  INFO(ideal.err << harsh.err);
  REQUIRE(ideal.exit_code == 0);
  REQUIRE(harsh.exit_code == 0);
  REQUIRE(plain.exit_code == 0);
  // The built-in simulation is the ideal profile: the same truth, the same fit.
  CHECK(first_matrix_row(plain.out) == first_matrix_row(ideal.out));
  // harsh draws another cage: another fit, still recovered against its own truth.
  CHECK(first_matrix_row(harsh.out) != first_matrix_row(ideal.out));
  CHECK(largest_matrix_error(ideal.out) < 6e-3);

  // A simulated magnetometer reference on the realistic profile's rig and chips.
  const auto sensor = run_harness({"characterize", "--cage", cage, "--reference", "rm3100", "--sim", "--sim-profile",
                                   "realistic", "--reference-calibration", "truth", "--seed", "2"});
  INFO(sensor.err);
  CHECK(sensor.exit_code == 0);
  CHECK_THAT(sensor.out, Contains("calibrated by the simulator's truth"));

  // A simulated scalar reference in the harsh profile's cage.
  const auto scalar = run_harness({"characterize", "--cage", cage, "--reference", "scalar:sim?noise_nT=0.01",
                                   "--sim-profile", "harsh", "--seed", "2"});
  INFO(scalar.err);
  CHECK(scalar.exit_code == 0);
}

TEST_CASE("characterize --sim-profile refuses an unknown name and a second simulation file and the lab",
          "[runner][characterize][sim]") {
  const std::string cage = source("cage/examples/sim.toml");
  auto r = run_harness({"characterize", "--cage", cage, "--reference", "sim", "--sim-profile", "stormy"});
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("stormy") && Contains("realistic"));
  r = run_harness({"characterize", "--cage", cage, "--reference", "sim", "--sim-profile", "ideal", "--sim-config",
                   source("scenarios/sim/harsh.toml")});
  CHECK(r.exit_code == 2);
  r = run_harness({"characterize", "--cage", cage, "--reference", "rm3100", "--sim-profile", "ideal",
                   "--reference-calibration", source("cage/examples/sim.toml")});
  CHECK(r.exit_code == 2);
  r = run_harness(
      {"characterize", "--cage", cage, "--reference", "scalar:serial:/dev/null?baud=9600", "--sim-profile", "ideal"});
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("--sim-profile"));
}
