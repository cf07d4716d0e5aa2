// SPDX-License-Identifier: MIT
// `harness characterize` writes the cage's [uncertainty]: against the simulator's ideal vector reference, and
// against a simulated scalar reference (coil constants and angles from |B|), which also judges the configured
// cage — consistent with a truthful statement, not with one that understates a 0.5 % error tenfold.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <catch2/catch.hpp>
#include <fmt/format.h>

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
    CHECK_THAT(r.out, Catch::Matchers::Contains("\n[coil]\n") && Catch::Matchers::Contains("\n[uncertainty]\n"));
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

TEST_CASE("characterize with a scalar reference recovers a mis-stated cage within the σ it writes",
          "[cage][cli][characterize][scalar][joint]") {
  // The realistic simulator's cage (supply gain and read-back errors, ripple, supply noise, drift and steps of
  // the ambient, mains pickup), its truth set here rather than drawn from the statement, and no supply offsets
  // (|B| alone cannot separate them: docs/characterize.md). The cage file is 0.2 % off in the x coil constant and
  // 0.05° off in the angle of the pair (x, y).
  TempDir dir;
  const std::string example = hh::read_text_file(hh::cage::test::example_path("sim.toml"));
  const hh::cage::CageConfig configured = hh::cage::test::example_config();
  const Eigen::Matrix3d& stated = configured.coil_matrix_uT_per_A;
  const double t = 0.05 * 3.14159265358979323846 / 180;
  Eigen::Matrix3d truth = stated;
  truth.col(0) *= 1.002;
  truth.col(0) = Eigen::Vector3d(std::cos(t) * truth(0, 0) - std::sin(t) * truth(1, 0),
                                 std::sin(t) * truth(0, 0) + std::cos(t) * truth(1, 0), truth(2, 0));
  std::string realistic = hh::read_text_file(std::string(HARNESS_SOURCE_DIR) + "/scenarios/sim/realistic.toml");
  realistic = realistic.substr(0, realistic.find("\n[", realistic.find("[cage]") + 1));
  for (const auto& [from, to] :
       {std::pair{"draw_from_stated_uncertainty = true", "draw_from_stated_uncertainty = false"},
        {"coil_matrix_error_relative = 0.003", ""},
        {"coil_nonorthogonality_sigma_deg = 0.1", ""},
        {"supply_offset_error_A = 5e-4", "supply_offset_error_A = 0"},
        {"supply_polarity_offset_error_A = 5e-4", "supply_polarity_offset_error_A = 0"},
        {"readback_offset_error_A = 5e-4", "readback_offset_error_A = 0"}}) {
    const auto at = realistic.find(from);
    REQUIRE(at != std::string::npos);
    realistic.replace(at, std::string(from).size(), to);
  }
  std::string sim_config = realistic + "\ntrue_coil_matrix_uT_per_A = [\n";
  for (int r = 0; r < 3; ++r)
    sim_config += fmt::format("  [{:.9f}, {:.9f}, {:.9f}],\n", truth(r, 0), truth(r, 1), truth(r, 2));
  sim_config += "]\n";
  const std::string sim_file = dir.write("sim-config.toml", sim_config);
  const std::string cage = dir.write("cage.toml", example);

  const auto configured_shape = hh::cage::coil_constants_and_angles(stated);
  constexpr double arcsec_per_rad = 180 * 3600 / 3.14159265358979323846;
  for (int seed = 1; seed <= 3; ++seed) {
    INFO("seed " << seed);
    const std::string out = (std::filesystem::path(dir.path()) / fmt::format("out{}.toml", seed)).string();
    const ProcessResult r =
        hh::test::run_harness({"characterize", "--cage", cage, "--reference", "scalar:sim", "--samples", "5",
                               "--sim-config", sim_file, "--seed", std::to_string(seed), "--out", out});
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
    CHECK_THAT(r.out, Catch::Matchers::Contains("the joint estimator, cage alone"));
    // What the fit reports with its σ (µT/A; arcsec), against the truth the fit sees (supply gains included).
    const std::regex constant(R"(coil constant ([xyz]): ([0-9.]+) ± ([0-9.]+) µT/A)");
    const std::regex angle(R"(orthogonality ([xyz]-[xyz]): ([-+0-9.]+) ± ([0-9.]+) arcsec)");
    const std::regex gains(R"(supply gains \[([0-9.]+), ([0-9.]+), ([0-9.]+)\])");
    std::smatch g;
    REQUIRE(std::regex_search(r.out, g, gains));
    const Eigen::Vector3d gain(std::stod(g[1]), std::stod(g[2]), std::stod(g[3]));
    const auto seen = hh::cage::coil_constants_and_angles(truth * gain.asDiagonal());
    int k = 0;
    for (auto it = std::sregex_iterator(r.out.begin(), r.out.end(), constant); it != std::sregex_iterator();
         ++it, ++k) {
      const double value = std::stod((*it)[2]), sigma = std::stod((*it)[3]);
      CHECK(sigma > 0);
      CHECK(std::abs(value - seen.coil_constant_uT_per_A(k)) < 4 * sigma);
      if (k == 0)  // the mis-statement, found to its σ
        CHECK(std::abs(value / configured_shape.coil_constant_uT_per_A(0) - 1.002 * gain(0)) <
              4 * sigma / configured_shape.coil_constant_uT_per_A(0));
    }
    CHECK(k == 3);
    k = 0;
    for (auto it = std::sregex_iterator(r.out.begin(), r.out.end(), angle); it != std::sregex_iterator(); ++it, ++k) {
      const double value = std::stod((*it)[2]), sigma = std::stod((*it)[3]);
      CHECK(std::abs(value - seen.orthogonality_rad(k) * arcsec_per_rad) < 4 * sigma + 0.1);
    }
    CHECK(k == 3);
    CHECK(seen.orthogonality_rad(0) * arcsec_per_rad - configured_shape.orthogonality_rad(0) * arcsec_per_rad ==
          Approx(-180).margin(1));
    // The written [uncertainty] is the fit's covariance: the diagonal elements' σ are the coil constants' σ.
    const hh::cage::CageConfig c = hh::cage::load_cage_config(out);
    REQUIRE(c.uncertainty);
    CHECK_THAT(c.uncertainty->source, Catch::Matchers::Contains("joint estimator"));
    const auto it = std::sregex_iterator(r.out.begin(), r.out.end(), constant);
    CHECK(c.uncertainty->matrix_sigma_uT_per_A(0, 0) == Approx(std::stod((*it)[3])).epsilon(0.05));
    CHECK(c.uncertainty->matrix_sigma_uT_per_A(0, 0) < 1e-3 * stated(0, 0));  // far tighter than the 0.3 % stated
  }
}
