// SPDX-License-Identifier: MIT
#pragma once
// Per-axis scale and orthogonality from the three axis sweeps (fields stepped along one coil axis at a
// time). For sweep a, with s = the commanded component along axis a, straight lines h = c + v·s (calibrated
// readings) and B = c' + w·s (commanded fields) are fitted by least squares. Then
//   scale_error_ppm[a] = (|v_a|/|w_a| − 1)·1e6,
//   orthogonality_arcsec for the pairs (x,y), (x,z), (y,z) = ∠(v_a, v_b) − ∠(w_a, w_b):
// the calibrated axes' angle minus the commanded axes' angle (positive: further apart than commanded).
#include <array>

#include <Eigen/Core>

#include "metrology/parameters.hpp"

namespace hh::metrology {

struct AxisSweep {
  Samples commanded_uT;   // 3 x N
  Samples calibrated_uT;  // 3 x N
};

struct AxisSweepScores {
  Eigen::Vector3d scale_error_ppm = Eigen::Vector3d::Zero();
  Eigen::Vector3d orthogonality_arcsec = Eigen::Vector3d::Zero();  // (x,y), (x,z), (y,z)
};

// Throws std::invalid_argument when a sweep has mismatched sizes or fewer than two distinct commanded
// values along its axis.
[[nodiscard]] AxisSweepScores axis_sweep_scores(const std::array<AxisSweep, 3>& sweeps);

}  // namespace hh::metrology
