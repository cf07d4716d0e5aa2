// SPDX-License-Identifier: MIT
#pragma once
// DIR/report.html: one self-contained file (no network, inline CSS, SVG and the 3D viewer's script), readable in a
// browser and in print: the verdict banner, provenance, per sensor its identity, every calibration model with
// uncertainties, scores, checks, budget, linearity, the 3D view and the direction-error map, plots; events.
// Every string from a scenario, config or device is escaped. Sections and ids: docs/report.md.
#include <string>

#include "analysis/run_analysis.hpp"

namespace hh::reports {

[[nodiscard]] std::string html_report(const analysis::RunAnalysis& run);

// Section ids present in every report (tests check them): verdict, provenance, summary, events, and per sensor
// (reports/report_ids.hpp) sensor-, calibrations-, budget-, linearity-, sphere3d-, direction-error-NAME.
}  // namespace hh::reports
