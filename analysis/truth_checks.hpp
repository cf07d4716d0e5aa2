// SPDX-License-Identifier: MIT
#pragma once
// Simulation: the simulator's truth through the same thresholds. The ideal calibration of the sensor as the
// commanded fields see it (Kc = K⁻¹, bc = −K⁻¹·b, truth_comparison.hpp) replaces every model's and is scored
// on the same samples (hold-out, orbit, ambient checks); the checks that do not depend on the calibration's
// values (coverage, accuracy, linearity, zero field) keep the estimate's. A check the estimate passes where
// the truth fails passes only by fitting what the linear model cannot describe.
#include <vector>

#include "analysis/checks.hpp"
#include "analysis/run_analysis.hpp"
#include "analysis/sensor_samples.hpp"

namespace hh::analysis {

// Empty without a truth.
[[nodiscard]] std::vector<Check> truth_checks(const SensorAnalysis& sensor, const SensorSamples& samples,
                                              const RunRecord& run, const Thresholds& thresholds);

}  // namespace hh::analysis
