// SPDX-License-Identifier: MIT
#pragma once
// The coverage factor of Hu et al. 2019: convex-hull volume of the calibrated samples over the volume of the sphere
// of radius H0, from the exact hull of all samples (Qhull).
#include <Eigen/Core>

#include "calib/types.hpp"

namespace hh::calib {

// Volume of the exact convex hull of all the points (Qhull). Throws CalibrationRefused for degenerate (flat)
// input.
[[nodiscard]] double hull_volume(const Samples& points);

// An affine map h = Kc·raw + bc maps the hull of the raw samples onto the hull of the calibrated ones and
// scales every volume by |det Kc|, so the hull can be computed on the raw samples (and in parallel with the
// fit): coverage = |det Kc| · V(raw hull) / (4/3 π H0³).
[[nodiscard]] double coverage_factor(double raw_hull_volume, const Eigen::Matrix3d& Kc, double H0);

// Qhull options used for the hull (chosen by measurement, see bench/calib and docs/figures.md).
inline constexpr const char* kQhullOptions = "Qt";
// From this many points the hull is built as two halves on two threads, then their vertices together
// (measured: 0.38 vs 0.51 s at 3e5 points, 1.3 vs 2.4 s at 1e6; slower than one hull at 1e5).
inline constexpr Eigen::Index kSplitHullAbove = 200000;

}  // namespace hh::calib
