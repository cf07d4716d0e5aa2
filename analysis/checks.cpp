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
      const std::optional<Model> parsed = parse_model(model);
      th.model = required(parsed && is_campaign_model(*parsed) ? parsed : std::nullopt,
                          where + ": '" + sensor + ".model'", "calibration", model);
    }
    for (const CheckName check : kThresholdChecks) {
      const char* name = to_string(check);
      if (!t.contains(name)) continue;
      if (!t.at(name).is_number())
        throw InputError(fmt::format("{}: '{}.{}': not a number: {}", where, sensor, name, t.at(name).dump()));
      th.limits[check] = t.at(name).get<double>();
    }
    out.emplace(sensor, std::move(th));
  }
  return out;
}

std::vector<Check> evaluate_checks(const SensorAnalysis& a, const Thresholds& t) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const ModelCalibration* m = a.model(t.model);
  const bool scored = m && m->ok && m->scores.magnitude_uT.n > 0;
  auto value_of = [&](CheckName name) {
    switch (name) {
      case CheckName::magnitude_rms_uT:
        return scored ? m->scores.magnitude_uT.rms : nan;
      case CheckName::magnitude_p95_uT:
        return scored ? m->scores.magnitude_uT.p95 : nan;
      case CheckName::vector_rms_uT:
        return scored ? m->scores.vector_uT.rms : nan;
      case CheckName::vector_p95_uT:
        return scored ? m->scores.vector_uT.p95 : nan;
      case CheckName::angle_rms_deg:
        return scored ? m->scores.angle_deg.rms : nan;
      case CheckName::coverage_min:
        return m && m->ok ? m->coverage : nan;
      case CheckName::drift_max_uT:
        return a.drift.max_uT.value_or(0.0);
      case CheckName::orbit_rms_uT:
        return a.orbit_error_uT ? a.orbit_error_uT->rms : nan;
      case CheckName::vector_U95_uT:
        return m && m->accuracy ? m->accuracy->vector_U95_uT : nan;
      case CheckName::linearity_max_deviation_uT:
        return a.linearity ? 1e-3 * a.linearity->max_deviation_nT : nan;
      case CheckName::zero_field_offset_uT:
        return a.zero_field ? 1e-3 * a.zero_field->offset_nT.cwiseAbs().maxCoeff() : nan;
      default:
        return nan;  // not a threshold
    }
  };
  std::vector<Check> checks;
  for (const CheckName name : kThresholdChecks) {
    const auto limit = t.limits.find(name);
    if (limit == t.limits.end()) continue;
    Check c;
    c.name = name;
    c.model = t.model;
    c.value = value_of(name);
    c.threshold = limit->second;
    c.lower_is_better = !higher_is_better(name);
    c.pass = std::isfinite(c.value) && (c.lower_is_better ? c.value <= c.threshold : c.value >= c.threshold);
    checks.push_back(c);
  }
  if (checks.empty()) return checks;
  const auto at_least = [&](CheckName name, double value, double minimum) {
    Check c;
    c.name = name;
    c.model = t.model;
    c.value = value;
    c.threshold = minimum;
    c.lower_is_better = false;
    c.pass = value >= minimum;
    checks.push_back(c);
  };
  at_least(CheckName::clean_fit_samples, static_cast<double>(a.n_fit), kMinCleanFitSamples);
  at_least(CheckName::clean_holdout_samples, static_cast<double>(a.n_holdout), kMinCleanHoldoutSamples);
  const double clean = static_cast<double>(a.n_samples - std::min(a.n_samples, a.flagged.total));
  at_least(CheckName::clean_share, a.n_samples ? clean / static_cast<double>(a.n_samples) : 0.0, kMinCleanShare);
  return checks;
}

}  // namespace hh::analysis
