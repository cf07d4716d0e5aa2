// SPDX-License-Identifier: MIT
#pragma once
// A run store → its RunAnalysis. Everything is derived from the record, so it can be redone at any time.
#include "analysis/run_analysis.hpp"
#include "analysis/run_record.hpp"

namespace hh::analysis {

[[nodiscard]] RunAnalysis analyse(RunRecord record);
[[nodiscard]] RunAnalysis analyse(const store::RunStore& store);

// "10 frozen, 2 saturated": the kinds of flagged samples by count.
[[nodiscard]] std::string flag_kinds(const FlaggedCounts& flagged);
// "12 flagged samples (10 frozen, 2 saturated)".
[[nodiscard]] std::string describe_flagged(const FlaggedCounts& flagged);

}  // namespace hh::analysis
