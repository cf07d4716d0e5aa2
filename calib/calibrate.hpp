#pragma once
// The calibration pipeline: checks → algebraic start → (robust screening) → geometric refinement →
// (model selection) → scale convention → residuals → uncertainties → coverage → adequacy.
#include "calib/types.hpp"

namespace hh::calib {

// Calibrates raw samples (3 x N, µT). Throws CalibrationRefused (with the reason) when the data do not
// determine a calibration, std::invalid_argument for invalid options. Every number in the result is finite.
[[nodiscard]] CalibrationResult calibrate(const Samples& raw, const CalibrationOptions& options);

// The known-magnitude fit with each sample's own magnitude (µT, one per column of raw, e.g. the commanded
// |B| of each set point or a scalar reference's reading): residual |Kc·raw + bc| − Hᵢ. Kc is symmetric
// (diagonal for Model::diagonal, refined on the geometric residual); options.field_magnitude_uT must be
// empty and options.robust false; H0 in the result is the mean magnitude. Defined in known_magnitudes.cpp.
[[nodiscard]] CalibrationResult calibrate(const Samples& raw, const Eigen::VectorXd& magnitudes_uT,
                                          const CalibrationOptions& options);

}  // namespace hh::calib
