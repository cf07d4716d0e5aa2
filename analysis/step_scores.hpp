// SPDX-License-Identifier: MIT
#pragma once
// The steps beyond the sphere sweep, scored with one calibration of the sensor: linearity from the magnitude
// steps, the zero-field offset from the null steps, per-axis scale and orthogonality from the axis sweeps
// (metrology/). A score whose steps are absent or insufficient is left absent; insufficient ones warn.
#include <string>
#include <vector>

#include "analysis/run_analysis.hpp"
#include "analysis/sensor_samples.hpp"
#include "analysis/uncertainty_budget.hpp"

namespace hh::analysis {

void score_steps(SensorAnalysis& sensor, const ModelCalibration& model, const SensorSamples& samples,
                 const RunRecord& run, const CageContext& cage, std::vector<std::string>& warnings);

}  // namespace hh::analysis
