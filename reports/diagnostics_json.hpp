#pragma once
// results.json's "diagnostics" of a sensor and of the run (docs/file-formats.md, "results.json").
#include <nlohmann/json.hpp>

#include "analysis/diagnostics.hpp"

namespace hh::reports {

[[nodiscard]] nlohmann::json diagnostics_json(const analysis::SensorDiagnostics& d);
[[nodiscard]] nlohmann::json run_diagnostics_json(const analysis::RunDiagnostics& d);

}  // namespace hh::reports
