// SPDX-License-Identifier: MIT
#pragma once
// The vector calibration a cage makes possible: with the commanded field B known for every sample, fit the
// 12 parameters of raw = K·B + b by linear least squares. Then Kc = K⁻¹, bc = −K⁻¹·b, and the polar
// decomposition K = R·S separates the mounting rotation R from the symmetric soft-iron/scale part S.
#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "calib/types.hpp"

namespace hh::calib {

struct VectorCalibration {
  Eigen::Matrix3d K;                // raw = K·B + b
  Eigen::Vector3d b;                // µT
  Eigen::Matrix3d Kc;               // calibrated h = Kc·raw + bc
  Eigen::Vector3d bc;               // µT
  Eigen::Matrix3d rotation;         // R of K = R·S (det +1): sensor frame from cage frame
  Eigen::Vector3d rotation_vector;  // axis · angle, rad
  double rotation_angle_deg = 0;
  Eigen::Matrix3d scale;  // S of K = R·S
  Eigen::Matrix3d sigma_K;
  Eigen::Vector3d sigma_b;
  Eigen::Matrix3d sigma_Kc;
  Eigen::Vector3d sigma_bc;
  Eigen::Vector3d sigma_rotation_vector_deg;
  Eigen::Vector3d residual_rms_uT;    // per raw axis
  double vector_residual_rms_uT = 0;  // RMS of |Kc·raw + bc − B|
  std::size_t n_samples = 0;          // given
  std::size_t n_used = 0;             // fitted (all but the outliers)
  std::vector<std::size_t> outliers;  // 0-based indices the robust fit excluded (robust_vector_fit.hpp)
};

// raw and commanded are 3 x N, µT, column i of each belonging together. Throws CalibrationRefused when the
// commanded fields do not span three dimensions (or N < 5), or a value is not finite.
[[nodiscard]] VectorCalibration fit_vector(const Samples& raw, const Samples& commanded);

// Given K and b, and the covariance of θ = (K row-major 9, b 3): σ of K and b, Kc, bc, the mounting rotation,
// and the σ of Kc, bc and the rotation vector by first-order propagation. Throws CalibrationRefused for a
// singular K. (fit_vector and the fit with disturbances share it.)
void complete_vector_calibration(VectorCalibration& v, const Eigen::Matrix<double, 12, 12>& cov);

// The rotation R minimising Σ|R·aᵢ − bᵢ|² (Kabsch / orthogonal Procrustes, det R = +1): aligns the output
// of a magnitude-only calibration with the commanded fields before vector errors are scored.
[[nodiscard]] Eigen::Matrix3d best_rotation(const Samples& a, const Samples& b);

// Polar decomposition K = R·S with R a proper rotation and S symmetric positive definite.
void polar_decompose(const Eigen::Matrix3d& K, Eigen::Matrix3d& R, Eigen::Matrix3d& S);

}  // namespace hh::calib
