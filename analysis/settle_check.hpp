// SPDX-License-Identifier: MIT
#pragma once
// The settle check: does the field still move during the dwell? Per set point the level of the dwell's first
// third against that of its last third (analysis/dwell_thirds.hpp: the mains removed where the run spread its
// instants over it), per axis, against the noise pooled over the run; and over the
// campaign, that difference regressed on the commanded step into the set point (a settling transient follows
// the step, an isolated disturbance does not).
#include <optional>

#include "analysis/diagnostics.hpp"
#include "analysis/run_analysis.hpp"
#include "analysis/sensor_samples.hpp"

namespace hh::analysis {

// Campaign-wide probability of one false per-set-point flag: the per-set-point threshold is χ²(3) at
// kSettleFalseAlarm / (set points checked).
inline constexpr double kSettleFalseAlarm = 0.01;
// The campaign-level transient: significant beyond this many σ.
inline constexpr double kSettleTransientSigma = 5.0;

// `model`: the calibration that maps readings to the cage frame (for the campaign-level regression); without
// one the per-set-point check alone.
[[nodiscard]] SettleCheck settle_check(const SensorSamples& samples, const RunRecord& run,
                                       const ModelCalibration* model);

}  // namespace hh::analysis
