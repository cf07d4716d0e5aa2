// SPDX-License-Identifier: MIT
// Characterisation: the design, the least-squares fit (exact on exact data), a run against the simulator that
// recovers its true coil matrix and ambient, and the rewritten configuration.
#include "cage/characterization.hpp"

#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>

#include "cage/sim/ideal_reference.hpp"
#include "common/errors.hpp"
#include "common/file_text.hpp"
#include "tests/cage/sim_fixture.hpp"

using namespace hh::cage;
using Catch::Matchers::Contains;

TEST_CASE("the design excites every axis and every pair within the limits", "[cage][characterize]") {
  const CageConfig config = test::example_config();
  const auto design = characterization_design(config, CharacterizationOptions{});
  REQUIRE(design.size() == 1 + 6 + 1 + 12 + 1);
  CHECK(design.front() == Eigen::Vector3d::Zero());
  CHECK(design.back() == Eigen::Vector3d::Zero());
  // 0.5 × 4 A = 2 A, but a pair must stay within 60 % of 150 µT: 90 / (√2 · |C column|) ≈ 1.34 A for x.
  const double ax = std::round(90.0 / (std::sqrt(2.0) * config.coil_matrix_uT_per_A.col(0).norm()) * 1000) / 1000;
  CHECK(design[1](0) == -ax);
  CHECK(design[2](0) == ax);
  for (const auto& currents : design) CHECK_NOTHROW(plan_currents(config, currents));

  CageConfig unipolar = config;
  unipolar.axes[2].polarity = PolarityMethod::none;
  unipolar.axes[2].relays.reset();
  for (const auto& currents : characterization_design(unipolar, CharacterizationOptions{})) CHECK(currents(2) >= 0);
}

TEST_CASE("the fit is exact on exact data, and refuses what it cannot determine", "[cage][characterize]") {
  Eigen::Matrix3d c;
  c << 47.6, 0.35, -0.22, 0.28, 48.9, 0.41, -0.31, 0.19, 50.3;
  const Eigen::Vector3d ambient(17.9, -2.5, -13.7);
  std::vector<CharacterizationPoint> points;
  for (const auto& i : characterization_design(test::example_config(), CharacterizationOptions{})) {
    CharacterizationPoint p;
    p.currents_A = i;
    p.mean_field_uT = c * i + ambient;
    points.push_back(p);
  }
  const CoilModelFit fit = fit_coil_model(points);
  CHECK((fit.matrix_uT_per_A - c).cwiseAbs().maxCoeff() < 1e-10);
  CHECK((fit.ambient_uT - ambient).cwiseAbs().maxCoeff() < 1e-10);
  CHECK(fit.residual_rms_uT.maxCoeff() < 1e-10);
  CHECK(fit.matrix_sigma_uT_per_A.maxCoeff() < 1e-9);
  CHECK(fit.points == 21);

  std::vector<CharacterizationPoint> flat(6);  // nothing moves: rank-deficient
  CHECK_THROWS_WITH(fit_coil_model(flat), Contains("rank-deficient"));
  CHECK_THROWS_AS(fit_coil_model(std::vector<CharacterizationPoint>(4)), hh::InputError);
}

TEST_CASE("characterisation against the simulator recovers its true matrix and ambient",
          "[cage][characterize][sim]") {
  hh::VirtualClock clock;
  const CageConfig config = test::example_config();
  sim::SimParameters params;  // the default simulation: matrix, ambient and supply gains differ from the file
  params.ambient_drift_amplitude_uT = 0;
  sim::SimulatedCage sim(config, params, clock);
  sim::IdealReference reference(sim, clock, params.reference_noise_uT, 99);
  Cage cage(sim.client_config(config), clock);
  CharacterizationOptions options;
  options.samples_per_point = 20;
  const auto points = run_characterization(cage, reference, options);
  CHECK_FALSE(cage.may_be_energised());
  const CoilModelFit fit = fit_coil_model(points);
  const auto& truth = sim.truth();
  // The model maps set currents to field, so the truth it should find includes each supply's gain error.
  Eigen::Matrix3d expected = truth.coil_matrix_uT_per_A;
  for (int j = 0; j < 3; ++j) expected.col(j) *= truth.supplies[static_cast<std::size_t>(j)].gain;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      INFO("C(" << r << "," << c << ") = " << fit.matrix_uT_per_A(r, c) << " ± " << fit.matrix_sigma_uT_per_A(r, c)
                << ", truth " << expected(r, c));
      CHECK(std::abs(fit.matrix_uT_per_A(r, c) - expected(r, c)) < 5 * fit.matrix_sigma_uT_per_A(r, c));
      CHECK(fit.matrix_sigma_uT_per_A(r, c) < 0.001);
    }
  for (int k = 0; k < 3; ++k)
    CHECK(std::abs(fit.ambient_uT(k) - truth.ambient_base_uT(k)) < 5 * fit.ambient_sigma_uT(k));
  // Residuals: the reference's noise averaged over 20 samples, ≈ 5 nT / √20 ≈ 1.1 nT.
  CHECK(fit.residual_rms_uT.maxCoeff() < 0.003);
  CHECK(fit.residual_rms_uT.minCoeff() > 0.0003);
}

TEST_CASE("the updated configuration replaces [coil] only and loads again", "[cage][characterize]") {
  std::string text = hh::read_text_file(test::example_path("sim.toml"));
  CoilModelFit fit;
  fit.matrix_uT_per_A << 48.1, 0.3, -0.2, 0.25, 49.0, 0.4, -0.3, 0.2, 50.0;
  fit.matrix_sigma_uT_per_A.setConstant(0.0012);
  fit.ambient_uT = Eigen::Vector3d(18.25, -2.75, -13.55);
  fit.ambient_sigma_uT.setConstant(0.0004);
  const std::string updated = updated_cage_config_text(text, "new.toml", fit, "line one\nline two");
  const CageConfig c = test::config_from(updated, "new.toml");
  CHECK(c.coil_matrix_uT_per_A.isApprox(fit.matrix_uT_per_A, 1e-9));
  CHECK(*c.given_ambient_uT == Eigen::Vector3d(18.25, -2.75, -13.55));
  CHECK(c.coil_matrix_sigma_uT_per_A->maxCoeff() == 0.0012);
  CHECK(updated.find("# line one\n# line two\n") != std::string::npos);
  // Everything outside [coil] is kept byte for byte.
  const auto before_coil = text.substr(0, text.find("[coil]"));
  CHECK(updated.substr(0, before_coil.size()) == before_coil);
  const auto limits = text.substr(text.find("[limits]"));
  CHECK(updated.substr(updated.find("[limits]")) == limits);

  // A model ambient (and its sub-table) is replaced by the measured one.
  const auto at = text.find("ambient_uT = [17.9, -2.5, -13.7]");
  text = text.substr(0, at) +
         "ambient = \"model\"\n\n[coil.ambient_model]\nlatitude_deg = -34.9\nlongitude_deg = -57.9\nheight_m = "
         "20\ndate = "
         "\"2026-06-01\"\n" +
         text.substr(at + std::string("ambient_uT = [17.9, -2.5, -13.7]").size());
  const std::string replaced = updated_cage_config_text(text, "new.toml", fit, "");
  CHECK(replaced.find("ambient_model") == std::string::npos);
  CHECK(test::config_from(replaced, "new.toml").given_ambient_uT.has_value());
}
