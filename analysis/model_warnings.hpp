// SPDX-License-Identifier: MIT
#pragma once
// What the linear calibration model cannot describe, found in the data: a linearity deviation beyond the noise
// (the magnitude steps), structure in the residuals per step kind (χ² of the dwell means against their noise),
// and a difference between the two sensors' calibrated fields beyond their noise (the field is not the same at
// their positions, beyond what each calibration absorbs). Each returns its finding; the warnings are phrased
// in diagnose.cpp.
#include <map>
#include <optional>
#include <vector>

#include "analysis/diagnostics.hpp"
#include "analysis/run_analysis.hpp"
#include "analysis/sensor_samples.hpp"

namespace hh::analysis {

// Below this χ² p a deviation is beyond the noise.
inline constexpr double kStructureSignificance = 1e-3;

// χ² p of the magnitude steps' scale errors about their weighted mean (std::nullopt with fewer than 3).
[[nodiscard]] std::optional<double> linearity_deviation_p(const metrology::Linearity& linearity);

// One entry per step kind that has coil-on set points (the sphere sweep's fit and hold-out points together,
// its 12 fitted parameters taken off the degrees of freedom).
[[nodiscard]] std::vector<ResidualStructure> residual_structure(const ModelCalibration& model,
                                                                const SensorSamples& samples, const RunRecord& run,
                                                                const std::map<int, Eigen::Vector3d>& commanded);

// Calibrated dwell means and their σ per set point (the hold-out set points), for the sensor comparison.
struct CalibratedDwells {
  std::map<int, std::pair<Eigen::Vector3d, Eigen::Vector3d>> by_setpoint;  // (mean µT, σ µT)
};
[[nodiscard]] CalibratedDwells calibrated_holdout(const ModelCalibration& model, const SensorSamples& samples,
                                                  const RunRecord& run);

[[nodiscard]] std::optional<SensorsDifference> sensors_difference(const std::string& name_a,
                                                                  const CalibratedDwells& a,
                                                                  const std::string& name_b,
                                                                  const CalibratedDwells& b);

}  // namespace hh::analysis
