// SPDX-License-Identifier: MIT
#pragma once
// Linearity of a calibrated sensor from the magnitude steps (fields of several magnitudes): the scale error
// at each magnitude, its trend (weighted least squares, slope in ppm per 10 µT), and the largest deviation
// of the measured magnitudes from their best straight line (independent linearity), in nT.
#include <vector>

#include <Eigen/Core>

#include "metrology/parameters.hpp"

namespace hh::metrology {

struct MagnitudeStep {
  double commanded_uT = 0;
  double measured_uT = 0;  // |calibrated reading|
  double sigma_uT = 0;     // 1σ of measured_uT (> 0)
};

// Steps from per-axis values: |h|, and σ_|h| = √(uᵀ diag(σ²) u) with u = h/|h|. 3 x N each.
[[nodiscard]] std::vector<MagnitudeStep> magnitude_steps(const Samples& commanded_uT, const Samples& calibrated_uT,
                                                         const Samples& calibrated_sigma_uT);

struct Linearity {
  std::vector<double> magnitudes_uT;          // one per distinct commanded magnitude, ascending
  std::vector<double> scale_error_ppm;        // (measured/commanded − 1)·1e6, weighted mean per magnitude
  std::vector<double> scale_error_sigma_ppm;  // its 1σ
  double slope_ppm_per_10uT = 0;
  double slope_sigma_ppm_per_10uT = 0;
  double max_deviation_nT = 0;  // max |measured − (a + b·commanded)| over the magnitudes
};

// Steps whose commanded magnitudes agree within `tolerance_relative` form one magnitude. Throws
// std::invalid_argument with fewer than two distinct magnitudes, or a σ that is not > 0, or a commanded
// magnitude that is not > 0.
[[nodiscard]] Linearity linearity(const std::vector<MagnitudeStep>& steps, double tolerance_relative = 1e-3);

}  // namespace hh::metrology
