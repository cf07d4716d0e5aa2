// SPDX-License-Identifier: MIT
#pragma once
// DIR/report.html: one self-contained file (no network, inline CSS and SVG), readable in a browser and in
// print: provenance, per sensor the result table in the published method's layout for every model with uncertainties,
// scores, checks and verdicts, plots, events. Every string from a scenario or config is escaped.
#include <string>

#include "analysis/run_analysis.hpp"

namespace hh::reports {

[[nodiscard]] std::string html_report(const analysis::RunAnalysis& run);

// Section ids present in every report (tests check them): provenance, summary, sensor-<name>, events.
}  // namespace hh::reports
