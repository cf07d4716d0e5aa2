// SPDX-License-Identifier: MIT
#pragma once
// The calibration pipeline: checks → algebraic start → (robust screening) → geometric refinement →
// (model selection) → scale convention → residuals → uncertainties → coverage → adequacy.
#include <stdexcept>

#include "calib/types.hpp"

namespace hh::calib {

// Calibrates raw samples (3 x N, µT). Throws CalibrationRefused (with the reason) when the data do not
// determine a calibration, std::invalid_argument for invalid options. Every number in the result is finite.
[[nodiscard]] CalibrationResult calibrate(const Samples& raw, const CalibrationOptions& options);

// The known-magnitude fit with each sample's own magnitude (µT, one per column of raw, e.g. the commanded
// |B| of each set point or a scalar reference's reading): residual |Kc·raw + bc| − Hᵢ; H0 in the result is
// their mean. The same fit as options.field_magnitudes_uT, for callers that hold the magnitudes apart.
[[nodiscard]] inline CalibrationResult calibrate(const Samples& raw, const Eigen::VectorXd& magnitudes_uT,
                                                 CalibrationOptions options) {
  if (options.field_magnitude_uT)
    throw std::invalid_argument("per-sample magnitudes and field_magnitude_uT: one or the other, not both");
  options.field_magnitudes_uT = magnitudes_uT;
  return calibrate(raw, options);
}

}  // namespace hh::calib
