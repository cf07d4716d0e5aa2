// SPDX-License-Identifier: MIT
// The stated uncertainty a vector characterisation writes: the fit's covariance combined with the reference's
// own systematic error, honest over many random references, and written into the configuration.
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include <catch2/catch.hpp>

#include "cage/characterization.hpp"
#include "common/errors.hpp"
#include "common/file_text.hpp"
#include "common/ordered_draws.hpp"
#include "tests/cage/sim_fixture.hpp"

using namespace hh::cage;
using Catch::Matchers::Contains;

TEST_CASE("the reference's stated uncertainty is read from its short form", "[cage][characterize][uncertainty]") {
  const ReferenceUncertainty u =
      parse_reference_uncertainty("scale_ppm=50,angle_arcsec=20,offset_nT=5,source=cert 9");
  CHECK(u.scale_relative == Approx(50e-6));
  CHECK(u.angle_rad == Approx(20 * 3.14159265358979323846 / 648000));
  CHECK(u.offset_uT == Eigen::Vector3d::Constant(0.005));
  CHECK(u.source == "cert 9");
  CHECK(parse_reference_uncertainty("").scale_relative == 0);
  CHECK_THROWS_WITH(parse_reference_uncertainty("scale_ppm=-1"), Contains("item 'scale_ppm=-1'"));
  CHECK_THROWS_WITH(parse_reference_uncertainty("scale=5"), Contains("unknown item 'scale'"));
  CHECK_THROWS_AS(parse_reference_uncertainty("offset_nT=5nT"), hh::InputError);
}

TEST_CASE("the combined covariance of a characterisation is honest over 300 random references",
          "[cage][characterize][uncertainty]") {
  const CageConfig config = test::example_config();
  const auto design = characterization_design(config, CharacterizationOptions{});
  const Eigen::Matrix3d c = config.coil_matrix_uT_per_A;
  const Eigen::Vector3d ambient(17.9, -2.5, -13.7);
  ReferenceUncertainty reference;
  reference.scale_relative = 300e-6;
  reference.angle_rad = 100e-6;
  reference.offset_uT = Eigen::Vector3d::Constant(0.02);
  const double noise_uT = 0.002;
  std::array<double, 12> sum_z2{};
  constexpr int draws = 300;
  for (int seed = 1; seed <= draws; ++seed) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
    std::normal_distribution<double> gauss(0.0, 1.0);
    // This draw's reference: (1 + E)·B + o, fixed over the run.
    Eigen::Matrix3d e;
    for (int k = 0; k < 3; ++k)
      for (int m = 0; m < 3; ++m) e(k, m) = (k == m ? reference.scale_relative : reference.angle_rad) * gauss(rng);
    Eigen::Vector3d o;
    for (int k = 0; k < 3; ++k) o(k) = reference.offset_uT(k) * gauss(rng);
    std::vector<CharacterizationPoint> points;
    for (const auto& i : design) {
      CharacterizationPoint p;
      p.currents_A = i;
      const Eigen::Vector3d noise = hh::draw_vector3([&] { return gauss(rng); });
      p.mean_field_uT = (Eigen::Matrix3d::Identity() + e) * (c * i + ambient) + o + noise_uT * noise;
      points.push_back(p);
    }
    const CoilModelFit fit = fit_coil_model(points);
    const auto cov = combined_coil_model_covariance(fit, reference);
    for (int q = 0; q < 12; ++q) {
      const double estimate = q < 9 ? fit.matrix_uT_per_A(q / 3, q % 3) : fit.ambient_uT(q - 9);
      const double truth = q < 9 ? c(q / 3, q % 3) : ambient(q - 9);
      sum_z2[static_cast<std::size_t>(q)] += std::pow(estimate - truth, 2) / cov(q, q);
    }
  }
  for (std::size_t q = 0; q < 12; ++q) {
    const double rms = std::sqrt(sum_z2[q] / draws);
    INFO("parameter " << q << ": RMS z " << rms);
    CHECK(rms > 0.8);
    CHECK(rms < 1.25);
  }
}

TEST_CASE("the written configuration carries the characterisation's uncertainty",
          "[cage][characterize][uncertainty]") {
  const std::string text = hh::read_text_file(test::example_path("sim.toml"));
  CoilModelFit fit;
  fit.matrix_uT_per_A << 48.1, 0.3, -0.2, 0.25, 49.0, 0.4, -0.3, 0.2, 50.0;
  fit.matrix_sigma_uT_per_A.setConstant(0.0012);
  fit.ambient_uT = Eigen::Vector3d(18.25, -2.75, -13.55);
  fit.ambient_sigma_uT.setConstant(0.0004);
  for (int q = 0; q < 9; ++q) fit.covariance(q, q) = 0.0012 * 0.0012;
  for (int q = 9; q < 12; ++q) fit.covariance(q, q) = 0.0004 * 0.0004;
  ReferenceUncertainty reference;
  reference.scale_relative = 1e-4;
  const auto cov = combined_coil_model_covariance(fit, reference);
  // A reference scale error scales its row of the matrix: σ² = σ_fit² + (1e-4·C(k, j))².
  CHECK(cov(4, 4) == Approx(0.0012 * 0.0012 + std::pow(1e-4 * 49.0, 2)));
  CHECK(cov(3, 4) == Approx(1e-8 * 0.25 * 49.0));  // and correlates it
  CHECK(cov(9, 9) == Approx(0.0004 * 0.0004 + std::pow(1e-4 * 18.25, 2)));

  const CageConfig old = test::example_config();
  const CageUncertainty u = characterized_uncertainty(cov, old.uncertainty, "characterisation 1");
  CHECK(u.matrix_sigma_uT_per_A(1, 1) == Approx(std::sqrt(cov(4, 4))));
  CHECK(u.current_gain_sigma_relative == Eigen::Vector3d::Zero());  // inside the fitted matrix
  // What the characterisation cannot see is carried over from the previous statement.
  CageUncertainty stated = *old.uncertainty;
  stated.current_offset_sigma_A = Eigen::Vector3d(0.001, 0.002, 0.003);
  stated.current_polarity_offset_sigma_A = Eigen::Vector3d(0.0005, 0.0006, 0.0007);
  const CageUncertainty carried = characterized_uncertainty(cov, stated, "characterisation 2");
  CHECK(carried.current_offset_sigma_A == stated.current_offset_sigma_A);
  CHECK(carried.current_polarity_offset_sigma_A == stated.current_polarity_offset_sigma_A);
  const CageConfig rewritten =
      test::config_from(updated_cage_config_text(text, "new.toml", fit, "c", carried), "new.toml");
  REQUIRE(rewritten.uncertainty);
  CHECK(rewritten.uncertainty->current_polarity_offset_sigma_A.isApprox(stated.current_polarity_offset_sigma_A));
  const std::string updated = updated_cage_config_text(text, "new.toml", fit, "c", u);
  const CageConfig c = test::config_from(updated, "new.toml");
  REQUIRE(c.uncertainty);
  CHECK(c.uncertainty->matrix_sigma_uT_per_A.isApprox(u.matrix_sigma_uT_per_A, 1e-5));
  CHECK(c.uncertainty->source == "characterisation 1");
  CHECK(updated.find("[uncertainty]") == updated.rfind("[uncertainty]"));  // replaced, not added
  CHECK(updated.substr(updated.find("[limits]")) == text.substr(text.find("[limits]")));

  // Without one, the old statement (about the old matrix) is dropped.
  const std::string dropped = updated_cage_config_text(text, "new.toml", fit, "c");
  CHECK(dropped.find("[uncertainty]") == std::string::npos);
  CHECK_FALSE(test::config_from(dropped, "new.toml").uncertainty);

  // A matrix and ambient given directly (scalar characterisation).
  const std::string direct =
      updated_cage_config_text(text, "new.toml", fit.matrix_uT_per_A, fit.ambient_uT, u, "scalar");
  const CageConfig d = test::config_from(direct, "new.toml");
  CHECK(d.coil_matrix_uT_per_A.isApprox(fit.matrix_uT_per_A, 1e-9));
  CHECK(d.coil_matrix_sigma_uT_per_A->isApprox(u.matrix_sigma_uT_per_A, 1e-3));
  CHECK(d.uncertainty->ambient_sigma_uT.isApprox(u.ambient_sigma_uT, 1e-5));
}
