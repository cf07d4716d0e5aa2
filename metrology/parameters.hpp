// SPDX-License-Identifier: MIT
#pragma once
// The 12 parameters of a calibration h = Kc·raw + bc as one vector, and the figures a budget line reports
// from their covariance.
#include <Eigen/Core>

namespace hh::metrology {

using Samples = Eigen::Matrix3Xd;  // 3 x N, µT
using Vector12d = Eigen::Matrix<double, 12, 1>;
using Matrix12d = Eigen::Matrix<double, 12, 12>;

struct FitParams {
  Eigen::Matrix3d Kc = Eigen::Matrix3d::Identity();
  Eigen::Vector3d bc = Eigen::Vector3d::Zero();  // µT
};

// Order: Kc row-major (entries 0..8), then bc (9..11, µT).
[[nodiscard]] Vector12d pack(const FitParams& p);
[[nodiscard]] FitParams unpack(const Vector12d& v);
[[nodiscard]] constexpr int kc_index(int row, int col) { return 3 * row + col; }
[[nodiscard]] constexpr int bc_index(int axis) { return 9 + axis; }

// What a covariance of the 12 parameters means for a user, at the calibration `at`:
// - offset_nT: 1σ of bc per axis, nT;
// - scale_ppm: 1σ of the diagonal Kc entries relative to their value, ppm;
// - angle_arcsec: the RMS small rotation of the calibrated frame, arcsec. The error δKc maps a calibrated
//   field h to an error δKc·Kc⁻¹·h; the antisymmetric part of E = δKc·Kc⁻¹ is a rotation by the vector
//   ω = ((E₃₂−E₂₃)/2, (E₁₃−E₃₁)/2, (E₂₁−E₁₂)/2), and angle_arcsec = √(E|ω|²) = √tr Cov(ω).
struct SourceFigures {
  Eigen::Vector3d offset_nT = Eigen::Vector3d::Zero();
  Eigen::Vector3d scale_ppm = Eigen::Vector3d::Zero();
  double angle_arcsec = 0;
};
[[nodiscard]] SourceFigures figures_of(const Matrix12d& covariance, const FitParams& at);

// The variances the figures stand for, in the order offset x, y, z, scale x, y, z, angle (nT², ppm², arcsec²).
// Each is linear in the covariance, so over a budget's independent lines they add up to the total's.
using FigureVariances = Eigen::Matrix<double, 7, 1>;
[[nodiscard]] FigureVariances figure_variances(const SourceFigures& figures);
// A line's share of each of the total's variances (0 … 1; 0 where the total's is 0): the shares of a budget's
// sources sum to 1 for every figure the budget determines.
[[nodiscard]] FigureVariances variance_shares(const SourceFigures& line, const SourceFigures& total);

// 1σ per entry of Kc and bc from a covariance.
[[nodiscard]] Eigen::Matrix3d sigma_Kc_of(const Matrix12d& covariance);
[[nodiscard]] Eigen::Vector3d sigma_bc_of(const Matrix12d& covariance);

}  // namespace hh::metrology
