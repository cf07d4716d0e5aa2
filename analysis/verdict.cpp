// SPDX-License-Identifier: MIT
#include "analysis/verdict.hpp"

#include <algorithm>

namespace hh::analysis {

Verdict sensor_verdict(const std::vector<Check>& checks) {
  if (checks.empty()) return Verdict::no_thresholds;
  return std::all_of(checks.begin(), checks.end(), [](const Check& c) { return c.pass; }) ? Verdict::pass
                                                                                          : Verdict::fail;
}

Verdict run_verdict(std::optional<store::RunStatus> status, const std::vector<SensorAnalysis>& sensors) {
  if (status != store::RunStatus::complete) return Verdict::incomplete;
  const auto is = [](Verdict v) { return [v](const SensorAnalysis& s) { return s.verdict == v; }; };
  if (std::any_of(sensors.begin(), sensors.end(), is(Verdict::fail))) return Verdict::fail;
  if (!sensors.empty() && std::all_of(sensors.begin(), sensors.end(), is(Verdict::pass))) return Verdict::pass;
  return Verdict::no_thresholds;
}

}  // namespace hh::analysis
