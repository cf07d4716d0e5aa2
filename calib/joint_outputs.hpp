// SPDX-License-Identifier: MIT
#pragma once
// Internal to the joint fit: what the fit reports, as one function of θ (and of the configured coil matrix, which
// sets the orientation), so that every output's covariance follows from θ's by one Jacobian.
#include <vector>

#include <Eigen/Core>

#include "calib/joint_model.hpp"

namespace hh::calib::joint {

// Output vector: the cage, then per sensor kSensorOutputs.
//   cage:   vec C row-major (9, configured frame), ambient at the campaign's middle (3), coil constants (3, µT/A),
//           axis angles less 90° (3, arcsec), supply offsets [axis][polarity] (6, A)
//   sensor: Kc row-major (9), bc (3, µT), intrinsic_vector (9), small rotation of K's polar factor about its
//           estimate (3, deg, cage frame)
inline constexpr int kCageOutputs = 24;
inline constexpr int kSensorOutputs = 24;
inline constexpr int kShapeAt = 12, kOffsetAt = 18;
inline constexpr int kIntrinsicAt = 12, kRotationAt = 21;

// The rotation Q that brings C_gauge closest to the configured matrix: argmin |Q·C_gauge − C_configured|.
[[nodiscard]] Eigen::Matrix3d orientation_of(const Eigen::Matrix3d& C_gauge, const Eigen::Matrix3d& configured);

struct OutputContext {
  Eigen::Matrix3d configured = Eigen::Matrix3d::Identity();
  Eigen::VectorXd legendre_middle;           // P_d(0)
  std::vector<Eigen::Matrix3d> rotation_at;  // each sensor's polar rotation at the estimate (cage frame)
};

[[nodiscard]] Eigen::VectorXd outputs(const Layout& layout, const Eigen::VectorXd& theta, const OutputContext& ctx);

// ∂outputs/∂θ and ∂outputs/∂vec(configured) by central differences (the maps are smooth and cheap).
[[nodiscard]] Eigen::MatrixXd outputs_jacobian(const Layout& layout, const Eigen::VectorXd& theta,
                                               const OutputContext& ctx);
[[nodiscard]] Eigen::MatrixXd orientation_jacobian(const Layout& layout, const Eigen::VectorXd& theta,
                                                   const OutputContext& ctx);

// The small rotation vector (rad) of Q(configured + δ) about Q(configured), per vec(configured) entry (3 x 9).
[[nodiscard]] Eigen::Matrix<double, 3, 9> orientation_rotation_jacobian(const Eigen::Matrix3d& C_gauge,
                                                                        const Eigen::Matrix3d& configured);

// The antisymmetric part of E as a rotation vector: ((E₃₂−E₂₃)/2, (E₁₃−E₃₁)/2, (E₂₁−E₁₂)/2).
[[nodiscard]] Eigen::Vector3d small_rotation(const Eigen::Matrix3d& E);

}  // namespace hh::calib::joint
