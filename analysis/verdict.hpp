// SPDX-License-Identifier: MIT
#pragma once
// Verdicts: a sensor passes when every check passes; a run passes when it completed and every sensor passed.
#include <optional>
#include <vector>

#include "analysis/run_analysis.hpp"

namespace hh::analysis {

// no_thresholds without checks, else pass or fail.
[[nodiscard]] Verdict sensor_verdict(const std::vector<Check>& checks);

// incomplete unless the run completed (an incomplete run is never a pass); then fail if any sensor failed,
// pass if every sensor passed, else no_thresholds.
[[nodiscard]] Verdict run_verdict(std::optional<store::RunStatus> status, const std::vector<SensorAnalysis>& sensors);

}  // namespace hh::analysis
