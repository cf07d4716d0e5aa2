// SPDX-License-Identifier: MIT
#include "synthetic_campaign.hpp"

#include <cmath>
#include <numbers>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include "calib/vector_fit.hpp"
#include "metrology/accuracy.hpp"

namespace hh::metrology::test {

Eigen::Matrix3d configured_coil_matrix() {
  Eigen::Matrix3d C;
  C << 100.0, 0.5, -0.3,  //
      0.2, 98.0, 0.4,     //
      -0.1, 0.3, 102.0;
  return C;
}

Eigen::Vector3d configured_ambient() { return {18.0, -4.0, 42.0}; }

Eigen::Matrix3d chip_K() {
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(1.5 * std::numbers::pi / 180, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
  Eigen::Matrix3d S;
  S << 1.03, 0.01, -0.004,  //
      0.01, 0.98, 0.006,    //
      -0.004, 0.006, 0.99;
  return R * S;
}

Eigen::Vector3d chip_b() { return {5.0, -3.0, 10.0}; }

SyntheticCampaign make_campaign(std::mt19937_64& rng, const CageUncertainty& u, const CampaignDesign& d) {
  std::normal_distribution<double> z;
  std::uniform_real_distribution<double> uniform(-0.5, 0.5);
  const Eigen::Matrix3d C = configured_coil_matrix();
  const Eigen::Vector3d A = configured_ambient();

  // The true cage: drawn from the stated uncertainty.
  Eigen::Matrix<double, 9, 1> e;
  for (int k = 0; k < 9; ++k) e[k] = z(rng);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> eig(u.coil_matrix_covariance);
  const Eigen::Matrix<double, 9, 1> dc =
      eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() * e;
  Eigen::Matrix3d C_true = C;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) C_true(r, c) += dc[3 * r + c];
  C_true *= 1 + u.coil_temperature_scale_sigma * z(rng);
  Eigen::Vector3d A_true = A, gain, offset;
  for (int a = 0; a < 3; ++a) {
    A_true[a] += u.ambient_sigma_uT[a] * z(rng);
    gain[a] = u.current_gain_sigma[a] * z(rng);
    offset[a] = u.current_offset_sigma_A[a] * z(rng);
  }

  SyntheticCampaign s;
  s.K_chip = chip_K();
  s.b_chip = chip_b();
  s.chip.Kc = s.K_chip.inverse();
  s.chip.bc = -s.chip.Kc * s.b_chip;
  const Samples targets = d.magnitude_uT * fibonacci_directions(d.directions);
  const Eigen::Index n = targets.cols();
  CampaignPoints& p = s.points;
  p.coil_uT_per_A = C;
  p.ambient_uT = A;
  p.current_A.resize(3, n);
  p.raw_uT.resize(3, n);
  p.raw_sigma_uT = Samples::Constant(3, n, d.noise_uT);
  p.drift_interval.resize(static_cast<std::size_t>(n));
  const Eigen::Matrix3d C_inv = C.inverse();
  Eigen::Vector3d drift = Eigen::Vector3d::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    const int interval = static_cast<int>(i) / d.points_per_interval;
    if (static_cast<int>(i) % d.points_per_interval == 0)
      for (int a = 0; a < 3; ++a) drift[a] = u.drift_sigma_uT[a] * z(rng);
    p.drift_interval[static_cast<std::size_t>(i)] = interval;
    Eigen::Vector3d I = C_inv * (targets.col(i) - A);
    I = (I / d.current_step_A).array().round() * d.current_step_A;
    p.current_A.col(i) = I;
    Eigen::Vector3d I_true;
    for (int a = 0; a < 3; ++a)
      I_true[a] = I[a] * (1 + gain[a]) + offset[a] * (u.offset_follows_polarity && I[a] < 0 ? -1.0 : 1.0) +
                  u.current_resolution_sigma_A[a] * std::sqrt(12.0) * uniform(rng);
    const Eigen::Vector3d B_true = C_true * I_true + A_true + drift;
    Eigen::Vector3d noise;
    for (int a = 0; a < 3; ++a) noise[a] = d.noise_uT * z(rng);
    p.raw_uT.col(i) = s.K_chip * B_true + s.b_chip + noise;
  }
  return s;
}

FitFunction vector_fit_function() {
  return [](const Samples& raw, const Samples& commanded, const Eigen::VectorXd&) {
    const calib::VectorCalibration v = calib::fit_vector(raw, commanded);
    return FitParams{v.Kc, v.bc};
  };
}

}  // namespace hh::metrology::test
