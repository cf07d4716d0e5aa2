// SPDX-License-Identifier: MIT
#pragma once
// Simulation only: each calibration's hold-out readings — every sample of every hold-out set point, as recorded
// (no drift correction: a user applies the calibration to what the chip reads) — against the true field the
// chip saw (RunRecord::true_field_seen_by), and the share of them within the model's stated vector U95. This is
// the claim beside the truth: results.json `scores_true`.
#include <string>
#include <vector>

#include "analysis/run_analysis.hpp"

namespace hh::analysis {

// `samples`: the sensor's records (for the joint model: with its fitted nonlinearity and temperature terms
// removed); std::nullopt without true fields or hold-out readings.
[[nodiscard]] std::optional<TrueScores> true_scores(const ModelCalibration& model,
                                                    const std::vector<store::SampleRecord>& samples,
                                                    const RunRecord& run, const std::string& sensor);

}  // namespace hh::analysis
