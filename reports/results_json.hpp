// SPDX-License-Identifier: MIT
#pragma once
// DIR/results.json: the analysis with stable keys (documented in docs/file-formats.md, "results.json").
#include <nlohmann/json.hpp>

#include "analysis/run_analysis.hpp"

namespace hh::reports {

inline constexpr const char* kResultsSchema = "helmholtz-harness-results/3";

[[nodiscard]] nlohmann::json results_json(const analysis::RunAnalysis& run);

}  // namespace hh::reports
