// SPDX-License-Identifier: MIT
// The known-magnitude fit with each set point's own commanded |B|: with 1 mA current steps on ~100 µT/A
// coils the commanded magnitudes spread by tens of nT, and holding them all to one H0 biases the fit.
#include <cmath>
#include <random>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <catch2/catch.hpp>

#include "calib/calibrate.hpp"
#include "metrology/accuracy.hpp"
#include "synthetic_campaign.hpp"

using namespace hh;
using metrology::Samples;

namespace {

struct Design {
  Samples raw_clean, commanded;
  Eigen::VectorXd magnitudes;
};

Design design() {
  const Eigen::Matrix3d C = metrology::test::configured_coil_matrix();
  const Eigen::Vector3d A = metrology::test::configured_ambient();
  const Samples targets = 50.0 * metrology::fibonacci_directions(200);
  Design d;
  d.commanded.resize(3, targets.cols());
  for (Eigen::Index i = 0; i < targets.cols(); ++i) {
    const Eigen::Vector3d I = ((C.inverse() * (targets.col(i) - A)) / 1e-3).array().round() * 1e-3;
    d.commanded.col(i) = C * I + A;
  }
  d.magnitudes = d.commanded.colwise().norm().transpose();
  d.raw_clean = (metrology::test::chip_K() * d.commanded).colwise() + metrology::test::chip_b();
  return d;
}

// The truth in the known-magnitude fit's gauge: the symmetric Kc with |Kc·raw + bc| = |B|.
void symmetric_truth(Eigen::Matrix3d& Kc, Eigen::Vector3d& bc) {
  const Eigen::Matrix3d K = metrology::test::chip_K();
  const Eigen::Matrix3d Kc_v = K.inverse();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(Kc_v.transpose() * Kc_v);
  Kc = eig.operatorSqrt();
  const Eigen::Matrix3d Q = Kc * K;  // orthogonal
  bc = Q * (-Kc_v * metrology::test::chip_b());
}

double max_error(const calib::CalibrationResult& r, const Eigen::Matrix3d& Kc, const Eigen::Vector3d& bc) {
  return std::max((r.Kc - Kc).cwiseAbs().maxCoeff(), (r.bc - bc).cwiseAbs().maxCoeff() / 50.0);
}

}  // namespace

TEST_CASE("the commanded magnitudes spread with the current steps") {
  const Design d = design();
  const Eigen::ArrayXd dev = d.magnitudes.array() - d.magnitudes.mean();
  CHECK(std::sqrt(dev.square().mean()) > 0.01);  // > 10 nT RMS
}

TEST_CASE("noise-free: per-sample magnitudes recover the chip exactly, one H0 does not") {
  const Design d = design();
  Eigen::Matrix3d Kc;
  Eigen::Vector3d bc;
  symmetric_truth(Kc, bc);
  calib::CalibrationOptions o;
  o.model = calib::Model::full;
  o.compute_coverage = false;
  const calib::CalibrationResult per_sample = calib::calibrate(d.raw_clean, d.magnitudes, o);
  calib::CalibrationOptions single = o;
  single.field_magnitude_uT = d.magnitudes.mean();
  const calib::CalibrationResult one_h0 = calib::calibrate(d.raw_clean, single);
  CHECK(max_error(per_sample, Kc, bc) < 1e-8);
  CHECK(per_sample.residual_rms_uT < 1e-8);
  CHECK(max_error(one_h0, Kc, bc) > 2e-5);  // tens of ppm
  CHECK(per_sample.known_magnitude);
  CHECK(per_sample.H0 == Approx(d.magnitudes.mean()));
}

TEST_CASE("with noise over 20 seeds: one H0 is biased by several σ, per-sample magnitudes are not") {
  const Design d = design();
  Eigen::Matrix3d Kc;
  Eigen::Vector3d bc;
  symmetric_truth(Kc, bc);
  calib::CalibrationOptions o;
  o.model = calib::Model::full;
  o.compute_coverage = false;
  o.noise_sigma_uT = 0.005;
  calib::CalibrationOptions single = o;
  single.field_magnitude_uT = d.magnitudes.mean();
  constexpr int kSeeds = 20;
  Eigen::Matrix<double, 12, 1> z_per = Eigen::Matrix<double, 12, 1>::Zero(), z_one = z_per, z2_per = z_per;
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed) + 100);
    std::normal_distribution<double> n(0, 0.005);
    Samples raw = d.raw_clean;
    for (Eigen::Index i = 0; i < raw.size(); ++i) raw(i) += n(rng);
    const auto per = calib::calibrate(raw, d.magnitudes, o);
    const auto one = calib::calibrate(raw, single);
    for (int k = 0; k < 9; ++k) {
      const int r = k / 3, c = k % 3;
      const double zp = (per.Kc(r, c) - Kc(r, c)) / per.sigma_Kc(r, c);
      z_per[k] += zp;
      z2_per[k] += zp * zp;
      z_one[k] += (one.Kc(r, c) - Kc(r, c)) / one.sigma_Kc(r, c);
    }
    for (int a = 0; a < 3; ++a) {
      const double zp = (per.bc[a] - bc[a]) / per.sigma_bc[a];
      z_per[9 + a] += zp;
      z2_per[9 + a] += zp * zp;
      z_one[9 + a] += (one.bc[a] - bc[a]) / one.sigma_bc[a];
    }
  }
  const Eigen::Matrix<double, 12, 1> mean_per = z_per / kSeeds, mean_one = z_one / kSeeds;
  const Eigen::Matrix<double, 12, 1> rms_per = (z2_per / kSeeds).cwiseSqrt();
  INFO("mean z per-sample " << mean_per.transpose() << "\nmean z one H0 " << mean_one.transpose());
  CHECK(mean_one.cwiseAbs().maxCoeff() > 3.0);
  CHECK(mean_per.cwiseAbs().maxCoeff() < 4.0 / std::sqrt(kSeeds));
  CHECK(rms_per.maxCoeff() < 1.6);
  CHECK(rms_per.minCoeff() > 0.5);
}

TEST_CASE("per-sample magnitudes: bad input refused") {
  const Design d = design();
  calib::CalibrationOptions o;
  CHECK_THROWS_AS(calib::calibrate(d.raw_clean, Eigen::VectorXd::Ones(3), o), std::invalid_argument);
  Eigen::VectorXd m = d.magnitudes;
  m[7] = -1;
  CHECK_THROWS_WITH(calib::calibrate(d.raw_clean, m, o), Catch::Contains("sample 7"));
  o.field_magnitude_uT = 50;
  CHECK_THROWS_WITH(calib::calibrate(d.raw_clean, d.magnitudes, o), Catch::Contains("not both"));
}
