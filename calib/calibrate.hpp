#pragma once
// The calibration pipeline: checks → algebraic start → (robust screening) → geometric refinement →
// (model selection) → scale convention → residuals → uncertainties → coverage → adequacy.
#include "calib/types.hpp"

namespace hh::calib {

// Calibrates raw samples (3 x N, µT). Throws CalibrationRefused (with the reason) when the data do not
// determine a calibration, std::invalid_argument for invalid options. Every number in the result is finite.
[[nodiscard]] CalibrationResult calibrate(const Samples& raw, const CalibrationOptions& options);

}  // namespace hh::calib
