// SPDX-License-Identifier: MIT
// A user's program of the calibration library, built outside the harness (tests/package): calibrates a
// rotation dataset whose truth differs from the fitted model (a full soft-iron matrix and hard iron, Gaussian
// noise plus the quantisation of a 13 nT count) and checks that the calibration recovers the truth.
// Exit 0 when it does; prints what it found either way. C++17, as a user's project may be.
#include <cmath>
#include <cstdio>
#include <random>

#include <Eigen/Dense>

#include "calib/calibrate.hpp"

int main() {
  std::mt19937_64 rng(20260101);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double H0 = 45.0, noise_uT = 0.05, lsb_uT = 0.013;
  Eigen::Matrix3d K;  // raw = K·h + b
  K << 1.08, 0.03, -0.02, 0.01, 0.94, 0.04, -0.03, 0.02, 1.02;
  const Eigen::Vector3d b(12.0, -7.5, 3.25);
  const int n = 1500;
  hh::calib::Samples raw(3, n);
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d d(normal(rng), normal(rng), normal(rng));
    const Eigen::Vector3d noise(normal(rng), normal(rng), normal(rng));
    Eigen::Vector3d r = K * (H0 * d.normalized()) + b + noise_uT * noise;
    for (int a = 0; a < 3; ++a) r[a] = lsb_uT * std::round(r[a] / lsb_uT);
    raw.col(i) = r;
  }
  hh::calib::CalibrationOptions options;
  options.model = hh::calib::Model::full;
  options.field_magnitude_uT = H0;
  const hh::calib::CalibrationResult c = hh::calib::calibrate(raw, options);

  // The fit determines Kc up to a rotation: compare the metric KcᵀKc with K⁻ᵀK⁻¹, and the centre with b.
  const Eigen::Matrix3d Kinv = K.inverse();
  const double metric_error = (c.Kc.transpose() * c.Kc - Kinv.transpose() * Kinv).cwiseAbs().maxCoeff();
  const double centre_error_uT = (c.centre_uT - b).norm();
  std::printf("n %zu, residual rms %.4f uT, metric error %.2e, centre error %.4f uT, coverage %.3f\n", c.n_samples,
              c.residual_rms_uT, metric_error, centre_error_uT, c.coverage.value_or(-1));
  const bool ok = c.n_samples == static_cast<std::size_t>(n) && c.residual_rms_uT < 2 * noise_uT &&
                  metric_error < 2e-3 && centre_error_uT < 0.05 && c.coverage && *c.coverage > 0.9;
  std::puts(ok ? "calibration recovered the truth" : "calibration did NOT recover the truth");
  return ok ? 0 : 1;
}
