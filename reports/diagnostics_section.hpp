// SPDX-License-Identifier: MIT
#pragma once
// The report's diagnostics: per sensor the temperature coefficients (with the simulation's truth beside them),
// the settle check, the ambient steps and the residual structure; for the run, the two sensors compared and
// the warnings about what the model cannot describe.
#include <string>

#include "analysis/run_analysis.hpp"

namespace hh::reports {

[[nodiscard]] std::string diagnostics_section(const analysis::SensorAnalysis& sensor);
[[nodiscard]] std::string run_diagnostics_section(const analysis::RunAnalysis& run);

}  // namespace hh::reports
