// SPDX-License-Identifier: MIT
#include "analysis/checks.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "common/errors.hpp"

namespace hh::analysis {

std::map<std::string, Thresholds> parse_thresholds(const RunRecord& run) {
  std::map<std::string, Thresholds> out;
  const auto text = run.meta_value(store::meta_key::thresholds);
  if (!text) return out;
  const std::string where = (run.dir / "run.sqlite").string() + ": run_meta 'thresholds'";
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(*text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("{}: not JSON: {}", where, e.what()));
  }
  if (!j.is_object()) throw InputError(where + ": not a JSON object");
  for (const auto& [sensor, t] : j.items()) {
    if (!t.is_object()) throw InputError(fmt::format("{}: '{}': not a JSON object", where, sensor));
    Thresholds th;
    if (t.contains("model")) {
      if (!t.at("model").is_string()) throw InputError(fmt::format("{}: '{}.model': not a string", where, sensor));
      const std::string model = t.at("model").get<std::string>();
      th.model = store::required(store::parse_calibration_kind(model), where + ": '" + sensor + ".model'",
                                 "calibration", model);
    }
    for (const char* name : kCheckNames) {
      if (!t.contains(name)) continue;
      if (!t.at(name).is_number())
        throw InputError(fmt::format("{}: '{}.{}': not a number: {}", where, sensor, name, t.at(name).dump()));
      th.limits[name] = t.at(name).get<double>();
    }
    out.emplace(sensor, std::move(th));
  }
  return out;
}

std::vector<Check> evaluate_checks(const SensorAnalysis& a, const Thresholds& t) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const ModelCalibration* m = a.model(t.model);
  const bool scored = m && m->ok && m->scores.magnitude_uT.n > 0;
  auto value_of = [&](const std::string& name) {
    if (name == "magnitude_rms_uT") return scored ? m->scores.magnitude_uT.rms : nan;
    if (name == "magnitude_p95_uT") return scored ? m->scores.magnitude_uT.p95 : nan;
    if (name == "vector_rms_uT") return scored ? m->scores.vector_uT.rms : nan;
    if (name == "vector_p95_uT") return scored ? m->scores.vector_uT.p95 : nan;
    if (name == "angle_rms_deg") return scored ? m->scores.angle_deg.rms : nan;
    if (name == "coverage_min") return m && m->ok ? m->coverage : nan;
    if (name == "drift_max_uT") return a.drift.max_uT.value_or(0.0);
    if (name == "orbit_rms_uT") return a.orbit_error_uT ? a.orbit_error_uT->rms : nan;
    if (name == "vector_U95_uT") return m && m->accuracy ? m->accuracy->vector_U95_uT : nan;
    if (name == "linearity_max_deviation_uT") return a.linearity ? 1e-3 * a.linearity->max_deviation_nT : nan;
    if (name == "zero_field_offset_uT")
      return a.zero_field ? 1e-3 * a.zero_field->offset_nT.cwiseAbs().maxCoeff() : nan;
    return nan;
  };
  std::vector<Check> checks;
  for (const char* name : kCheckNames) {
    const auto limit = t.limits.find(name);
    if (limit == t.limits.end()) continue;
    Check c;
    c.name = name;
    c.model = t.model;
    c.value = value_of(name);
    c.threshold = limit->second;
    c.lower_is_better = c.name != "coverage_min";
    c.pass = std::isfinite(c.value) && (c.lower_is_better ? c.value <= c.threshold : c.value >= c.threshold);
    checks.push_back(c);
  }
  if (checks.empty()) return checks;
  const auto at_least = [&](const char* name, double value, double minimum) {
    Check c;
    c.name = name;
    c.model = t.model;
    c.value = value;
    c.threshold = minimum;
    c.lower_is_better = false;
    c.pass = value >= minimum;
    checks.push_back(c);
  };
  at_least("clean_fit_samples", static_cast<double>(a.n_fit), kMinCleanFitSamples);
  at_least("clean_holdout_samples", static_cast<double>(a.n_holdout), kMinCleanHoldoutSamples);
  const double clean = static_cast<double>(a.n_samples - std::min(a.n_samples, a.flagged.total));
  at_least("clean_share", a.n_samples ? clean / static_cast<double>(a.n_samples) : 0.0, kMinCleanShare);
  return checks;
}

}  // namespace hh::analysis
