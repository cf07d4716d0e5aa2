// SPDX-License-Identifier: MIT
#pragma once
// Refusals before any fit: data that cannot determine a calibration get a reason, never a NaN.
#include "calib/types.hpp"

namespace hh::calib {

// Throws CalibrationRefused when a sample is not finite, when there are no more samples than the
// `parameters` to fit, or when the samples lie (to within 2 % of their extent) on a plane — the signature
// of a rotation about one axis only, which leaves the offset and scale along the plane normal undetermined.
void check_samples(const Samples& raw, int parameters);
// The two halves of check_samples: every value finite; then count and planarity.
void check_finite(const Samples& raw);
void check_count_and_shape(const Samples& raw, int parameters);

// Smallest over largest standard deviation of the samples about their mean (principal axes).
[[nodiscard]] double thickness_ratio(const Samples& raw);

inline constexpr double kMinThicknessRatio = 0.02;

}  // namespace hh::calib
