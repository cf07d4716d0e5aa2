// SPDX-License-Identifier: MIT
#pragma once
// The verdict banner at the top of the report (id "verdict"): per sensor pass, fail or incomplete; each failing
// check with its value, threshold and margin; and the basis of the accuracy claim, as results.json has it at
// sensors.NAME.accuracy.MODEL.basis for the model the verdict judges.
#include <optional>
#include <string>

#include "analysis/run_analysis.hpp"

namespace hh::reports {

// Headroom of a check: threshold − value when lower is better, value − threshold otherwise, so a negative
// margin is by how much the check fails. NaN when the value could not be computed.
[[nodiscard]] double check_margin(const analysis::Check& c);
// The margin relative to the threshold (NaN for a zero threshold or a NaN margin).
[[nodiscard]] double check_margin_relative(const analysis::Check& c);

// What the banner says of one sensor: its verdict (pass, fail, no thresholds), or incomplete when the run did not
// complete (a verdict is never given on part of a campaign).
[[nodiscard]] Verdict banner_verdict(const analysis::SensorAnalysis& a, std::optional<store::RunStatus> status);

[[nodiscard]] std::string verdict_banner(const analysis::RunAnalysis& run);

}  // namespace hh::reports
