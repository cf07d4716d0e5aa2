// SPDX-License-Identifier: MIT
// Scalar characterisation: coil constants and axis angles from |B| alone — exact on exact data, honest σ over
// many random draws of a cage that differs from its configuration, a run through the simulated cage, and the
// cage-consistency check for a cage that states its uncertainty truthfully, one that understates it, and one
// that states none.
#include "cage/scalar_characterization.hpp"

#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include "cage/current_plan.hpp"
#include "common/errors.hpp"
#include "tests/cage/sim_fixture.hpp"

using namespace hh::cage;
using Catch::Matchers::Contains;

namespace {

constexpr double arcsec = 3.14159265358979323846 / (180.0 * 3600.0);

// The configured matrix with its coil constants scaled by (1 + scale) and each axis tilted: the x axis towards
// y by tilt(0), the z axis towards x by tilt(1) and towards y by tilt(2) (radians).
Eigen::Matrix3d distorted(const Eigen::Matrix3d& c, const Eigen::Vector3d& scale, const Eigen::Vector3d& tilt) {
  Eigen::Matrix3d t = c;
  for (int j = 0; j < 3; ++j) t.col(j) *= 1 + scale(j);
  t.col(0) += tilt(0) * c.col(1).normalized() * t.col(0).norm();
  t.col(2) += (tilt(1) * c.col(0).normalized() + tilt(2) * c.col(1).normalized()) * t.col(2).norm();
  return t;
}

std::vector<ScalarPoint> readings(const std::vector<Eigen::Vector3d>& design, const Eigen::Matrix3d& c,
                                  const Eigen::Vector3d& ambient, double sigma_uT, std::mt19937_64* rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<ScalarPoint> points;
  for (const auto& i : design) {
    ScalarPoint p;
    p.currents_A = i;
    p.magnitude_uT = (c * i + ambient).norm() + (rng ? sigma_uT * gauss(*rng) : 0.0);
    p.sigma_uT = sigma_uT;
    points.push_back(p);
  }
  return points;
}

}  // namespace

TEST_CASE("the scalar fit recovers coil constants and angles exactly from exact |B|", "[cage][scalar]") {
  const CageConfig config = test::example_config();
  const auto design = scalar_characterization_design(config);
  CHECK(design.size() == 21 + 8);
  for (const auto& i : design) CHECK_NOTHROW(plan_currents(config, i));
  const Eigen::Matrix3d truth = distorted(config.coil_matrix_uT_per_A, Eigen::Vector3d(2e-3, -1e-3, 4e-3),
                                          Eigen::Vector3d(30 * arcsec, -20 * arcsec, 50 * arcsec));
  const Eigen::Vector3d ambient(18.2, -2.7, -13.5);
  const ScalarCoilFit fit =
      fit_scalar_coil_model(readings(design, truth, ambient, 1e-5, nullptr), config.coil_matrix_uT_per_A);
  const CoilConstantsAndAngles expected = coil_constants_and_angles(truth);
  CHECK((fit.geometry.coil_constant_uT_per_A - expected.coil_constant_uT_per_A).cwiseAbs().maxCoeff() < 1e-8);
  CHECK((fit.geometry.orthogonality_rad - expected.orthogonality_rad).cwiseAbs().maxCoeff() < 1e-9);
  // The matrix itself up to a rotation, which |B| cannot see: same CᵀC, same |B| everywhere.
  CHECK((fit.matrix_uT_per_A.transpose() * fit.matrix_uT_per_A - truth.transpose() * truth).cwiseAbs().maxCoeff() <
        1e-6);
  for (const auto& i : design)
    CHECK((fit.matrix_uT_per_A * i + fit.ambient_uT).norm() == Approx((truth * i + ambient).norm()).epsilon(1e-10));
  CHECK(fit.chi2 < 1e-6);
  CHECK(fit.dof == 19);

  CHECK_THROWS_WITH(fit_scalar_coil_model(std::vector<ScalarPoint>(10), config.coil_matrix_uT_per_A),
                    Contains("at least 11"));
  auto one_axis = readings(design, truth, ambient, 1e-5, nullptr);
  for (auto& p : one_axis) p.currents_A(2) = 0;
  CHECK_THROWS_WITH(fit_scalar_coil_model(one_axis, config.coil_matrix_uT_per_A), Contains("too few directions"));
  auto no_sigma = readings(design, truth, ambient, 1e-5, nullptr);
  no_sigma[3].sigma_uT = 0;
  CHECK_THROWS_AS(fit_scalar_coil_model(no_sigma, config.coil_matrix_uT_per_A), hh::InputError);
}

TEST_CASE("the scalar fit's σ is honest over 200 draws", "[cage][scalar]") {
  const CageConfig config = test::example_config();
  const auto design = scalar_characterization_design(config);
  const Eigen::Matrix3d truth = distorted(config.coil_matrix_uT_per_A, Eigen::Vector3d(5e-3, -3e-3, 2e-3),
                                          Eigen::Vector3d(60 * arcsec, -40 * arcsec, 25 * arcsec));
  const CoilConstantsAndAngles expected = coil_constants_and_angles(truth);
  const Eigen::Vector3d ambient(18.2, -2.7, -13.5);
  const double sigma_uT = 0.2e-3;  // 0.2 nT per point
  std::array<double, 6> sum_z2{};
  std::array<double, 6> sum_z{};
  constexpr int draws = 200;
  for (int seed = 1; seed <= draws; ++seed) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
    const ScalarCoilFit fit =
        fit_scalar_coil_model(readings(design, truth, ambient, sigma_uT, &rng), config.coil_matrix_uT_per_A);
    for (int j = 0; j < 3; ++j) {
      const double zs = (fit.geometry.coil_constant_uT_per_A(j) - expected.coil_constant_uT_per_A(j)) /
                        fit.coil_constant_sigma_uT_per_A(j);
      const double za =
          (fit.geometry.orthogonality_rad(j) - expected.orthogonality_rad(j)) / fit.orthogonality_sigma_rad(j);
      sum_z2[static_cast<std::size_t>(j)] += zs * zs;
      sum_z2[3 + static_cast<std::size_t>(j)] += za * za;
      sum_z[static_cast<std::size_t>(j)] += zs;
      sum_z[3 + static_cast<std::size_t>(j)] += za;
    }
  }
  for (std::size_t q = 0; q < 6; ++q) {
    const double rms = std::sqrt(sum_z2[q] / draws);
    const double mean = sum_z[q] / draws;
    INFO("parameter " << q << ": RMS z " << rms << ", mean z " << mean);
    CHECK(rms > 0.8);
    CHECK(rms < 1.25);
    CHECK(std::abs(mean) < 3.0 / std::sqrt(draws));  // no bias beyond 3 standard errors
  }
}

TEST_CASE("a scalar characterisation through the simulated cage finds its true geometry", "[cage][scalar][sim]") {
  hh::VirtualClock clock;
  const CageConfig config = test::example_config();
  sim::SimParameters params;
  params.ambient_drift_amplitude_uT = 0;
  params.supply_gain_error_relative = 0;  // the fit maps set currents: a gain error would be part of its truth
  sim::SimulatedCage sim(config, params, clock);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double noise_uT = 1e-5;  // 0.01 nT
  ScalarSampler reference;
  reference.name = "simulated scalar";
  reference.sigma_uT = noise_uT;
  reference.read_uT = [&] {
    clock.sleep_s(0.1);
    return sim.true_field_uT(clock.now_s()).norm() + noise_uT * gauss(rng);
  };
  std::vector<ScalarPoint> points;
  {
    Cage cage(sim.client_config(config), clock);
    points = run_scalar_characterization(cage, reference, 5, 0.5);
    CHECK_FALSE(cage.may_be_energised());
  }
  REQUIRE(points.size() == 29);
  const ScalarCoilFit fit = fit_scalar_coil_model(points, config.coil_matrix_uT_per_A);
  const CoilConstantsAndAngles truth = coil_constants_and_angles(sim.truth().coil_matrix_uT_per_A);
  for (int j = 0; j < 3; ++j) {
    INFO("axis " << j);
    CHECK(std::abs(fit.geometry.coil_constant_uT_per_A(j) - truth.coil_constant_uT_per_A(j)) <
          5 * fit.coil_constant_sigma_uT_per_A(j));
    CHECK(std::abs(fit.geometry.orthogonality_rad(j) - truth.orthogonality_rad(j)) <
          5 * fit.orthogonality_sigma_rad(j));
    CHECK(fit.coil_constant_sigma_uT_per_A(j) / truth.coil_constant_uT_per_A(j) < 20e-6);
  }
  // The written statement loads as a configuration again.
  const CageUncertainty u = scalar_characterized_uncertainty(fit, config.uncertainty, "scalar run");
  CHECK(u.matrix_sigma_uT_per_A.maxCoeff() > 0);
  CHECK(u.source == "scalar run");
}

TEST_CASE("the cage-consistency check", "[cage][scalar][consistency]") {
  const CageConfig configured = test::example_config();
  // A campaign's set points: directions over the sphere at three magnitudes (one magnitude alone cannot
  // determine the geometry: its points all lie on one quadric), plus the null step.
  std::vector<Eigen::Vector3d> fields{Eigen::Vector3d::Zero()};
  for (const double radius : {25.0, 50.0, 75.0})
    for (int k = 0; k < 40; ++k) {
      const double z = -1 + (2 * k + 1) / 40.0;
      const double phi = k * 2.399963;
      fields.emplace_back(radius * std::sqrt(1 - z * z) * std::cos(phi),
                          radius * std::sqrt(1 - z * z) * std::sin(phi), radius * z);
    }
  const double ref_sigma_uT = 0.05e-3;
  // `negative_offset_A`: what each supply adds to its negative polarity's current (the truth, not the plan).
  auto observe = [&](const CageConfig& config, const Eigen::Matrix3d& true_matrix, std::uint64_t seed,
                     const Eigen::Vector3d& negative_offset_A = Eigen::Vector3d::Zero()) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> gauss(0.0, 1.0);
    std::vector<ScalarObservation> out;
    for (const auto& b : fields) {
      ScalarObservation o;
      o.commanded_field_uT = b;
      Eigen::Vector3d i = plan_field(config, b).quantised_currents_A;
      for (int k = 0; k < 3; ++k)
        if (i(k) < 0) i(k) += negative_offset_A(k);
      o.reference_magnitude_uT = (true_matrix * i + config.ambient_uT()).norm() + ref_sigma_uT * gauss(rng);
      o.reference_sigma_uT = ref_sigma_uT;
      out.push_back(o);
    }
    return out;
  };

  CageConfig stated = configured;
  stated.uncertainty->matrix_relative_sigma = Eigen::Vector3d::Constant(5e-4);  // 0.05 %
  stated.uncertainty->matrix_sigma_uT_per_A = Eigen::Matrix3d::Zero();
  for (int j = 0; j < 3; ++j)
    stated.uncertainty->matrix_sigma_uT_per_A.col(j).setConstant(5e-4 *
                                                                 configured.coil_matrix_uT_per_A.col(j).norm());
  stated.uncertainty->current_gain_sigma_relative.setZero();
  stated.uncertainty->current_polarity_offset_sigma_A.setZero();  // its own section below

  SECTION("a cage within its stated uncertainty is consistent") {
    int consistent = 0;
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      // The truth drawn from the statement itself.
      std::mt19937_64 rng(seed + 1000);
      std::normal_distribution<double> gauss(0.0, 1.0);
      Eigen::Matrix3d truth = configured.coil_matrix_uT_per_A;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) truth(r, c) += stated.uncertainty->matrix_sigma_uT_per_A(r, c) * gauss(rng);
      const CageConsistency result = check_cage_consistency(stated, observe(stated, truth, seed));
      consistent += result.consistent ? 1 : 0;
      CHECK(result.uncertainty_stated);
    }
    CHECK(consistent >= 17);  // α = 0.01: nearly all
  }
  SECTION("coil constants 0.5 % off a statement of 0.05 % are not") {
    const Eigen::Matrix3d truth =
        distorted(configured.coil_matrix_uT_per_A, Eigen::Vector3d(5e-3, 5e-3, -5e-3), Eigen::Vector3d::Zero());
    const CageConsistency result = check_cage_consistency(stated, observe(stated, truth, 3));
    CHECK_FALSE(result.consistent);
    CHECK(result.chi2_p < 1e-6);
    for (int j = 0; j < 3; ++j) {
      CHECK(std::abs(result.coil_constant_error_ppm(j)) == Approx(5000).margin(50));
      CHECK(result.coil_constant_sigma_ppm(j) == Approx(500).epsilon(0.1));  // the statement dominates
    }
    CHECK(result.coil_constant_error_ppm(2) < 0);
    CHECK_THAT(result.basis, Contains("stated uncertainty"));
  }
  SECTION("an axis 100 arcsec out of square is seen in its pair") {
    const Eigen::Matrix3d truth =
        distorted(configured.coil_matrix_uT_per_A, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 100 * arcsec));
    const CageConsistency result = check_cage_consistency(stated, observe(stated, truth, 4));
    const CoilConstantsAndAngles expected = coil_constants_and_angles(truth);
    const CoilConstantsAndAngles config_geometry = coil_constants_and_angles(configured.coil_matrix_uT_per_A);
    const double expected_yz = (expected.orthogonality_rad(2) - config_geometry.orthogonality_rad(2)) / arcsec;
    CHECK(std::abs(expected_yz) > 90);
    CHECK(result.orthogonality_error_arcsec(2) ==
          Approx(expected_yz).margin(3 * result.fit.orthogonality_sigma_rad(2) / arcsec));
  }
  SECTION("a negative polarity's offset within its statement is covered; left out of it, it is a false alarm") {
    CageConfig with = stated;
    with.uncertainty->matrix_sigma_uT_per_A *= 0.02;  // the polarity offset dominates
    with.uncertainty->current_polarity_offset_sigma_A = Eigen::Vector3d::Constant(2e-3);
    CageConfig without = with;
    without.uncertainty->current_polarity_offset_sigma_A.setZero();
    int consistent_with = 0, consistent_without = 0;
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      std::mt19937_64 rng(seed + 2000);
      std::normal_distribution<double> gauss(0.0, 1.0);
      const Eigen::Vector3d p(2e-3 * gauss(rng), 2e-3 * gauss(rng), 2e-3 * gauss(rng));
      const auto points = observe(with, configured.coil_matrix_uT_per_A, seed, p);
      const CageConsistency a = check_cage_consistency(with, points), b = check_cage_consistency(without, points);
      consistent_with += a.consistent ? 1 : 0;
      consistent_without += b.consistent ? 1 : 0;
      for (int j = 0; j < 3; ++j) CHECK(a.coil_constant_sigma_ppm(j) > 1.5 * b.coil_constant_sigma_ppm(j));
    }
    CHECK(consistent_with >= 17);
    CHECK(consistent_without <= 10);
  }
  SECTION("without a stated uncertainty the configuration is taken as exact, and the basis says so") {
    CageConfig none = configured;
    none.uncertainty.reset();
    const CageConsistency exact = check_cage_consistency(none, observe(none, configured.coil_matrix_uT_per_A, 5));
    CHECK_FALSE(exact.uncertainty_stated);
    CHECK(exact.consistent);
    CHECK_THAT(exact.basis, Contains("states no uncertainty"));
    const Eigen::Matrix3d truth =
        distorted(configured.coil_matrix_uT_per_A, Eigen::Vector3d(2e-4, 0, 0), Eigen::Vector3d::Zero());
    CHECK_FALSE(check_cage_consistency(none, observe(none, truth, 6)).consistent);
  }
}
