// SPDX-License-Identifier: MIT
// `harness characterize` writes the cage's [uncertainty]: against the simulator's ideal vector reference, and
// against a simulated scalar reference (coil constants and angles from |B|), which also judges the configured
// cage — consistent with a truthful statement, not with one that understates a 0.5 % error tenfold.
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <catch2/catch.hpp>

#include "cage/cage_config.hpp"
#include "cage/scalar_characterization.hpp"
#include "common/file_text.hpp"
#include "run_process.hpp"
#include "tests/cage/sim_fixture.hpp"

using hh::test::ProcessResult;
using hh::test::TempDir;

TEST_CASE("characterize with the ideal vector reference writes the fit's uncertainty",
          "[cage][cli][characterize][uncertainty]") {
  TempDir dir;
  const std::string out = (std::filesystem::path(dir.path()) / "vector.toml").string();
  const ProcessResult r = hh::test::run_harness({"characterize", "--cage", hh::cage::test::example_path("sim.toml"),
                                                 "--reference", "sim", "--samples", "5", "--out", out});
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  const hh::cage::CageConfig c = hh::cage::load_cage_config(out);
  REQUIRE(c.uncertainty);
  CHECK_THAT(c.uncertainty->source, Catch::Matchers::Contains("vector characterisation") &&
                                        Catch::Matchers::Contains("exact in simulation"));
  CHECK(c.uncertainty->matrix_sigma_uT_per_A.isApprox(*c.coil_matrix_sigma_uT_per_A, 1e-3));
  CHECK(c.uncertainty->matrix_sigma_uT_per_A.maxCoeff() < 0.01);
  CHECK(c.uncertainty->current_gain_sigma_relative == Eigen::Vector3d::Zero());

  // A stated reference uncertainty widens it: 300 ppm of scale on ≈ 49 µT/A is ≈ 0.015 µT/A.
  const ProcessResult widened =
      hh::test::run_harness({"characterize", "--cage", hh::cage::test::example_path("sim.toml"), "--reference", "sim",
                             "--samples", "5", "--reference-uncertainty", "scale_ppm=300", "--out", out});
  INFO(widened.out << widened.err);
  REQUIRE(widened.exit_code == 0);
  const hh::cage::CageConfig w = hh::cage::load_cage_config(out);
  CHECK(w.uncertainty->matrix_sigma_uT_per_A(1, 1) > 0.014);
  CHECK(w.uncertainty->matrix_sigma_uT_per_A(1, 1) < 0.016);
  CHECK_THAT(w.uncertainty->source, Catch::Matchers::Contains("300 ppm"));

  const ProcessResult bad = hh::test::run_harness({"characterize", "--cage", hh::cage::test::example_path("sim.toml"),
                                                   "--reference", "sim", "--reference-uncertainty", "scale=3"});
  CHECK(bad.exit_code == 2);
  CHECK_THAT(bad.err, Catch::Matchers::Contains("unknown item 'scale'"));
}

TEST_CASE("characterize with a simulated scalar reference writes the |B| model and judges the configured cage",
          "[cage][cli][characterize][scalar]") {
  TempDir dir;
  const std::string example = hh::read_text_file(hh::cage::test::example_path("sim.toml"));
  const hh::cage::CageConfig configured = hh::cage::test::example_config();
  const std::string out = (std::filesystem::path(dir.path()) / "scalar.toml").string();

  // The true matrix 0.5 % off the configured one in every coil constant.
  Eigen::Matrix3d truth = configured.coil_matrix_uT_per_A;
  truth.col(0) *= 1.005;
  truth.col(1) *= 0.995;
  truth.col(2) *= 1.005;
  std::string sim_config =
      "[cage]\nsupply_gain_error_relative = 0\nambient_drift_amplitude_uT = 0\ntrue_coil_matrix_uT_per_A = [\n";
  for (int r = 0; r < 3; ++r)
    sim_config += "  [" + std::to_string(truth(r, 0)) + ", " + std::to_string(truth(r, 1)) + ", " +
                  std::to_string(truth(r, 2)) + "],\n";
  sim_config += "]\n";
  const std::string sim_file = dir.write("sim-config.toml", sim_config);

  SECTION("a statement that covers the error: consistent, and the new matrix has the true coil constants") {
    const std::string cage = dir.write(
        "honest.toml",
        std::regex_replace(example, std::regex("matrix_relative_sigma = 0.003"), "matrix_relative_sigma = 0.006"));
    const ProcessResult r =
        hh::test::run_harness({"characterize", "--cage", cage, "--reference", "scalar:sim?noise_nT=0.01", "--samples",
                               "3", "--sim-config", sim_file, "--out", out});
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
    CHECK_THAT(r.out, Catch::Matchers::Contains("29 points"));
    CHECK_THAT(r.out, Catch::Matchers::Contains("the configured cage is consistent"));
    const hh::cage::CageConfig c = hh::cage::load_cage_config(out);
    REQUIRE(c.uncertainty);
    CHECK_THAT(c.uncertainty->source, Catch::Matchers::Contains("scalar characterisation"));
    const auto found = hh::cage::coil_constants_and_angles(c.coil_matrix_uT_per_A);
    const auto expected = hh::cage::coil_constants_and_angles(truth);
    for (int j = 0; j < 3; ++j)
      CHECK(std::abs(found.coil_constant_uT_per_A(j) / expected.coil_constant_uT_per_A(j) - 1) < 20e-6);
    CHECK(c.axes[2].endpoint.text() == "tcp:127.0.0.1:1502?unit=3");  // the rest of the file is untouched
  }
  SECTION("a statement of 0.05 %: not consistent") {
    const std::string cage = dir.write(
        "optimistic.toml",
        std::regex_replace(example, std::regex("matrix_relative_sigma = 0.003"), "matrix_relative_sigma = 0.0005"));
    const ProcessResult r = hh::test::run_harness(
        {"characterize", "--cage", cage, "--reference", "scalar:sim", "--samples", "3", "--sim-config", sim_file});
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
    CHECK_THAT(r.out, Catch::Matchers::Contains("NOT consistent"));
    CHECK_THAT(r.out, Catch::Matchers::Contains("no --out: nothing written"));
  }
}

TEST_CASE("characterize refuses a bad scalar reference before anything is energised",
          "[cage][cli][characterize][scalar]") {
  const std::string cage = hh::cage::test::example_path("sim.toml");
  const ProcessResult spec =
      hh::test::run_harness({"characterize", "--cage", cage, "--reference", "scalar:tcp:1.2.3.4"});
  CHECK(spec.exit_code == 2);
  CHECK_THAT(spec.err, Catch::Matchers::Contains("must be serial:DEVICE"));
  // No instrument: exit 4 naming the port (the lab cage at 127.0.0.1:1502 is never contacted).
  const ProcessResult port = hh::test::run_harness(
      {"characterize", "--cage", cage, "--reference", "scalar:serial:/dev/no-such-ttyUSB7?baud=9600"});
  CHECK(port.exit_code == 4);
  CHECK_THAT(port.err, Catch::Matchers::Contains("/dev/no-such-ttyUSB7: cannot open"));
  const ProcessResult mixed =
      hh::test::run_harness({"characterize", "--cage", cage, "--reference", "scalar:serial:/dev/ttyUSB1",
                             "--reference-calibration", "x.json"});
  CHECK(mixed.exit_code == 2);
}
