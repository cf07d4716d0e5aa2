// SPDX-License-Identifier: MIT
#include "calib/dipole_fit.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Cholesky>
#include <catch2/catch.hpp>

#include "calib/disturbance_fit.hpp"
#include "calib/errors.hpp"

using namespace hh::calib;

namespace {

// A torquer rod of 2 A·m²/A (0.2 A·m² at 0.1 A) 3 cm from the MMC5983MA, 10 cm from the RM3100.
const Eigen::Vector3d kMoment(1.2, -0.5, 1.5);
const Eigen::Vector3d kRod(0.03, 0.02, -0.01);
const Eigen::Vector3d kMmc(0.01, 0.0, 0.0);
const Eigen::Vector3d kRm(-0.06, 0.05, 0.02);

std::vector<DipoleObservation> observe(const std::vector<Eigen::Vector3d>& sensors, const Eigen::Matrix3d& cov_rel,
                                       std::mt19937_64* rng) {
  std::vector<DipoleObservation> out;
  int k = 0;
  for (const auto& s : sensors) {
    DipoleObservation o;
    o.sensor = "s";
    o.sensor += std::to_string(k++);
    o.position_m = s;
    const Eigen::Vector3d B = dipole_field_uT(kMoment, s - kRod);
    o.covariance = B.squaredNorm() * cov_rel;  // relative noise: the same z for near and far sensors
    o.field_uT_per_A = B;
    if (rng) {
      std::normal_distribution<double> g(0, 1);
      const Eigen::Vector3d z(g(*rng), g(*rng), g(*rng));
      o.field_uT_per_A += Eigen::LLT<Eigen::Matrix3d>(o.covariance).matrixL() * z;
    }
    out.push_back(o);
  }
  return out;
}

}  // namespace

TEST_CASE("dipole field: on axis 2μ/r³ and across −μ/r³ (µ0/4π = 1e-7)", "[calib][dipole]") {
  // 0.2 A·m² at 5 cm on its axis: 1e-7·2·0.2/0.05³ T = 320 µT.
  CHECK(dipole_field_uT(Eigen::Vector3d(0, 0, 0.2), Eigen::Vector3d(0, 0, 0.05)).z() == Approx(320.0));
  CHECK(dipole_field_uT(Eigen::Vector3d(0, 0, 0.2), Eigen::Vector3d(0.05, 0, 0)).z() == Approx(-160.0));
}

// The channel's position known to ±3 cm (the satellite's drawings).
DipoleSearch near_rod() {
  DipoleSearch s;
  s.min_m = kRod - Eigen::Vector3d::Constant(0.03);
  s.max_m = kRod + Eigen::Vector3d::Constant(0.03);
  return s;
}

TEST_CASE("dipole fit: two sensors' exact fields give the moment and position", "[calib][dipole]") {
  const Eigen::Matrix3d cov = 1e-6 * Eigen::Matrix3d::Identity();
  const DipoleFit f = fit_dipole(observe({kMmc, kRm}, cov, nullptr), near_rod());
  CAPTURE(f.position_m.transpose(), f.moment_Am2_per_A.transpose(), f.solutions);
  CHECK((f.position_m - kRod).norm() < 1e-8);
  CHECK((f.moment_Am2_per_A - kMoment).norm() < 1e-7);
  CHECK(f.dof == 0);
  CHECK_FALSE(f.chi2_p);
  CHECK(f.solutions == 1);
  CHECK((f.sigma_position_m.array() > 0).all());
  // Over the whole ±20 cm box two sensors leave the model ambiguous: the truth is one of the exact roots.
  const DipoleFit wide = fit_dipole(observe({kMmc, kRm}, cov, nullptr));
  CHECK(wide.solutions >= 2);
  CHECK(std::any_of(wide.alternatives.begin(), wide.alternatives.end(), [](const auto& a) {
    return (a.position_m - kRod).norm() < 1e-8 && (a.moment_Am2_per_A - kMoment).norm() < 1e-7 && a.chi2 < 1e-12;
  }));
  // A third sensor removes the ambiguity.
  const DipoleFit three = fit_dipole(observe({kMmc, kRm, Eigen::Vector3d(0.0, -0.05, 0.04)}, cov, nullptr));
  CHECK(three.solutions == 1);
  CHECK((three.position_m - kRod).norm() < 1e-8);
}

TEST_CASE("dipole fit: σ of moment and position match 500 noisy draws; a third sensor gives a χ²",
          "[calib][dipole][uncertainty]") {
  const Eigen::Matrix3d cov = 1e-6 * Eigen::Matrix3d::Identity();  // 0.1 % of the field per component
  std::mt19937_64 rng(42);
  double z2 = 0;
  int n = 0, within = 0;
  const int draws = 500;
  for (int d = 0; d < draws; ++d) {
    const DipoleFit f = fit_dipole(observe({kMmc, kRm}, cov, &rng), near_rod());
    for (int a = 0; a < 3; ++a)
      for (const double z : {(f.position_m[a] - kRod[a]) / f.sigma_position_m[a],
                             (f.moment_Am2_per_A[a] - kMoment[a]) / f.sigma_moment_Am2_per_A[a]}) {
        z2 += z * z;
        ++n;
        within += std::abs(z) < 2 ? 1 : 0;
      }
  }
  CHECK(std::sqrt(z2 / n) == Approx(1.0).margin(0.08));
  CHECK(static_cast<double>(within) / n == Approx(0.9545).margin(0.02));

  int p_below = 0;
  for (int d = 0; d < 200; ++d) {
    const DipoleFit f = fit_dipole(observe({kMmc, kRm, Eigen::Vector3d(0.0, -0.05, 0.04)}, cov, &rng));
    CHECK(f.dof == 3);
    REQUIRE(f.chi2_p);
    p_below += *f.chi2_p < 0.05 ? 1 : 0;
  }
  CHECK(p_below <= 22);  // Binomial(200, 0.05): 10 ± 3
}

TEST_CASE("dipole fit: the raw-frame coupling is taken to the body frame", "[calib][dipole]") {
  DisturbanceChannel ch;
  ch.coupling_uT_per_A = Eigen::Vector3d(1, 2, 3);
  ch.covariance_coupling = Eigen::Vector3d(0.01, 0.04, 0.09).asDiagonal();
  const Eigen::Matrix3d Kc = 2.0 * Eigen::Matrix3d::Identity();
  const DipoleObservation o = observation_in_body_frame("mmc", kMmc, ch, Kc);
  CHECK(o.field_uT_per_A == Eigen::Vector3d(2, 4, 6));
  CHECK(o.covariance(2, 2) == Approx(0.36));
}

TEST_CASE("dipole fit: refusals", "[calib][dipole]") {
  const Eigen::Matrix3d cov = 1e-6 * Eigen::Matrix3d::Identity();
  auto one = observe({kMmc}, cov, nullptr);
  CHECK_THROWS_WITH(fit_dipole(one), Catch::Contains("two sensors"));
  auto same = observe({kMmc, kMmc}, cov, nullptr);
  CHECK_THROWS_WITH(fit_dipole(same), Catch::Contains("one position"));
  auto singular = observe({kMmc, kRm}, cov, nullptr);
  singular[1].covariance.setZero();
  CHECK_THROWS_WITH(fit_dipole(singular), Catch::Contains("not positive definite"));
}
