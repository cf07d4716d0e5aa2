// SPDX-License-Identifier: MIT
#pragma once
// The scenario's thresholds (run_meta "thresholds", JSON: {"rm3100": {"model": "vector", "magnitude_rms_uT":
// 0.05, "vector_rms_uT": 0.1, "angle_rms_deg": 0.2, "coverage_min": 0.8, "drift_max_uT": 0.5}}) and the
// checks of one sensor against them.
#include <map>
#include <string>
#include <vector>

#include "analysis/run_analysis.hpp"
#include "analysis/run_record.hpp"

namespace hh::analysis {

struct Thresholds {
  Model model = Model::vector;         // the calibration the checks judge
  std::map<CheckName, double> limits;  // by threshold (kThresholdChecks)
};

// By sensor name; empty when the run has none. hh::InputError naming the sensor and key when malformed.
[[nodiscard]] std::map<std::string, Thresholds> parse_thresholds(const RunRecord& run);

// What a sensor's data must hold before any threshold can pass it, checked whenever it has thresholds (a few
// clean set points of a mostly saturated sensor are no evidence): clean samples (no flag) in the fit and in the
// hold-out, and the share of its samples that are clean.
inline constexpr double kMinCleanFitSamples = 24;  // two per parameter of the 12-parameter vector model
inline constexpr double kMinCleanHoldoutSamples = 6;
inline constexpr double kMinCleanShare = 0.9;

// One Check per limit, in kThresholdChecks order, then the three data checks above (clean_fit_samples,
// clean_holdout_samples, clean_share). A value that cannot be computed (no model, no hold-out points)
// is NaN and fails.
[[nodiscard]] std::vector<Check> evaluate_checks(const SensorAnalysis& sensor, const Thresholds& thresholds);

}  // namespace hh::analysis
