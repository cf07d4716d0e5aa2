// SPDX-License-Identifier: MIT
#pragma once
// The report's uncertainty part of one sensor: a budget table per calibration model (sources as rows), the
// accuracy statement with its basis, the linearity plot (scale error against magnitude with 1σ error bars),
// and the zero-field and axis-sweep results.
#include <string>

#include "analysis/run_analysis.hpp"

namespace hh::reports {

[[nodiscard]] std::string uncertainty_section(const analysis::SensorAnalysis& sensor,
                                              const analysis::RunAnalysis& run);

}  // namespace hh::reports
