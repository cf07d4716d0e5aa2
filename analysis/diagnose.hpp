// SPDX-License-Identifier: MIT
#pragma once
// The diagnostics of a run (analysis/diagnostics.hpp): per sensor the settle check, ambient steps, residual
// structure and temperature scale coefficients; over the run the temperature offset coefficients (against the
// other sensor), the two sensors' difference, the simulation's truth beside the estimates, and the warnings.
#include <map>
#include <string>

#include "analysis/run_analysis.hpp"
#include "analysis/sensor_samples.hpp"

namespace hh::analysis {

// `commanded`: as CageContext::commanded; `temperature`: the scale coefficients (fit_temperature_scale), fitted
// before the budgets that use them.
[[nodiscard]] SensorDiagnostics diagnose_sensor(const SensorAnalysis& sensor, const SensorSamples& samples,
                                                const RunRecord& run, const std::map<int, Eigen::Vector3d>& commanded,
                                                TemperatureCoefficients temperature);

// After every sensor: into run.sensors[*].diagnostics and run.diagnostics; each warning also appended to
// run.warnings (as "sensor: kind: message").
void diagnose_run(RunAnalysis& run, const std::map<std::string, SensorSamples>& samples);

}  // namespace hh::analysis
