// SPDX-License-Identifier: MIT
#pragma once
// results.json's "diagnostics" of a sensor and of the run (docs/file-formats.md, "results.json").
#include <nlohmann/json.hpp>

#include "analysis/run_analysis.hpp"

namespace hh::reports {

// The sensor's diagnostics and, in simulation, its truth_checks.
[[nodiscard]] nlohmann::json diagnostics_json(const analysis::SensorAnalysis& sensor);
[[nodiscard]] nlohmann::json run_diagnostics_json(const analysis::RunDiagnostics& d);

}  // namespace hh::reports
