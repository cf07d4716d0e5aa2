// SPDX-License-Identifier: MIT
#pragma once
// Algebraic (linear least-squares) quadric fits: the axis-aligned ellipsoid of Hu et al. 2019, and the
// general ellipsoid that starts the geometric refinement.
#include <Eigen/Core>

#include "calib/types.hpp"

namespace hh::calib {

// The ellipsoid {r : (r - centre)^T shape (r - centre) = 1} in raw space.
struct Ellipsoid {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Matrix3d shape = Eigen::Matrix3d::Identity();  // symmetric positive definite
};

// The published equations (Hu et al. 2019): least squares on x² + A y² + B z² + F x + G y + H z + I = 0 (one row per
// sample), centre (−F/2, −G/2A, −H/2B), radii √S, √(S/A), √(S/B) with S = F²/4 + G²/4A + H²/4B − I. Solved in
// centred, scaled coordinates, an exact reparametrisation of the same least-squares problem (the residual vector is
// unchanged), so the answer is the published method's to rounding while the normal equations stay well conditioned.
// Throws CalibrationRefused when the quadric is not an ellipsoid.
struct AxisAlignedFit {
  Eigen::Vector3d centre;
  Eigen::Vector3d radii;
  // First-order covariance of (centre, radii) of this estimator per unit variance of the raw per-axis noise:
  // the algebraic residual of sample i moves by ∇Q·δxᵢ, so Cov = (DᵀD)⁻¹ (Σ |∇Qᵢ|² DᵢᵀDᵢ) (DᵀD)⁻¹, carried
  // through the completion of squares.
  Eigen::Matrix<double, 6, 6> unit_covariance;
};
[[nodiscard]] AxisAlignedFit fit_axis_aligned_ellipsoid(const Samples& raw);

// Least squares on x² + A y² + B z² + C xy + D xz + E yz + F x + G y + H z + I = 0 (coefficient of x² fixed
// to 1), same reparametrisation. Throws CalibrationRefused when the quadric is not an ellipsoid.
[[nodiscard]] Ellipsoid fit_general_ellipsoid(const Samples& raw);

// The calibration that maps an ellipsoid onto a sphere of radius H0 = mean semi-axis:
// Kc = H0 · shape^(1/2) (symmetric positive-definite square root), bc = −Kc · centre.
struct SphereMap {
  Eigen::Matrix3d Kc;
  Eigen::Vector3d bc;
  double H0;
};
[[nodiscard]] SphereMap sphere_map_of(const Ellipsoid& ellipsoid);
[[nodiscard]] SphereMap sphere_map_of(const AxisAlignedFit& fit);

}  // namespace hh::calib
