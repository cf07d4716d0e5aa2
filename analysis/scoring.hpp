// SPDX-License-Identifier: MIT
#pragma once
// Scores of calibrated readings against the commanded fields: per model on the hold-out samples, and per set
// point (dwell means) for the drift track, the orbit replay, the residual plot and the sensor comparison.
#include <map>
#include <optional>

#include <Eigen/Core>

#include "analysis/run_analysis.hpp"
#include "analysis/sensor_samples.hpp"

namespace hh::analysis {

// |h| − |B|, |h − B| and the angle between them over the columns of raw (readings) and cmd (commanded).
[[nodiscard]] ModelScores score(const ModelCalibration& model, const calib::Samples& raw, const calib::Samples& cmd);

// With the vector model: the ambient track (drift), the orbit replay and the hold-out residual per set point,
// into `a`. Returns the hold-out dwell means by set point (for compare_sensors); empty without a vector model.
std::map<int, Eigen::Vector3d> score_setpoints(SensorAnalysis& a, const SensorSamples& samples, const RunRecord& run);

// |h_a − h_b| over the hold-out set points both sensors measured; std::nullopt unless exactly two sensors.
[[nodiscard]] std::optional<ErrorStats> compare_sensors(
    const std::map<std::string, std::map<int, Eigen::Vector3d>>& holdout_means);

}  // namespace hh::analysis
