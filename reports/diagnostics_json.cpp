// SPDX-License-Identifier: MIT
#include "reports/diagnostics_json.hpp"

#include <cmath>

#include "common/eigen_json.hpp"

namespace hh::reports {
namespace {

using namespace analysis;

template <typename T>
nlohmann::json or_null(const std::optional<T>& v) {
  if (!v) return nullptr;
  if constexpr (std::is_same_v<T, Eigen::Vector3d>)
    return json_of(*v);
  else
    return *v;
}

nlohmann::json warnings_json(const std::vector<ModelWarning>& warnings) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& w : warnings) out.push_back({{"kind", to_string(w.kind)}, {"message", w.message}});
  return out;
}

nlohmann::json temperature_json(const TemperatureCoefficients& c) {
  return {{"estimated", c.estimated},
          {"reason", c.estimated ? nlohmann::json(nullptr) : nlohmann::json(c.reason)},
          {"spread_C", c.spread_C},
          {"reference_C", c.estimated ? nlohmann::json(c.reference_C) : nlohmann::json(nullptr)},
          {"smoothing_degree", c.smoothing_degree},
          {"setpoints", c.n_samples},
          {"scale_per_C", c.estimated ? json_of(c.scale_per_C) : nlohmann::json(nullptr)},
          {"scale_sigma_per_C", c.estimated ? json_of(c.scale_sigma_per_C) : nlohmann::json(nullptr)},
          {"offset_uT_per_C", or_null(c.offset_uT_per_C)},
          {"offset_sigma_uT_per_C", or_null(c.offset_sigma_uT_per_C)},
          {"offset_reference", c.offset_uT_per_C ? nlohmann::json(c.offset_reference) : nlohmann::json(nullptr)},
          {"offset_checks", c.n_checks},
          {"sim_truth", c.truth_scale_per_C
                            ? nlohmann::json{{"scale_per_C", or_null(c.truth_scale_per_C)},
                                             {"offset_uT_per_C", or_null(c.truth_offset_uT_per_C)},
                                             {"chip_offset_uT_per_C", or_null(c.truth_chip_offset_uT_per_C)}}
                            : nlohmann::json(nullptr)}};
}

}  // namespace

nlohmann::json diagnostics_json(const SensorAnalysis& sensor) {
  const SensorDiagnostics& d = sensor.diagnostics;
  nlohmann::json o;
  o["temperature"] = temperature_json(d.temperature);
  const SettleCheck& s = d.settle;
  o["settle"] = {{"pass", s.pass()},
                 {"setpoints_checked", s.n_checked},
                 {"noise_uT", json_of(s.noise_uT)},
                 {"threshold_chi2", s.threshold_chi2},
                 {"false_alarm", s.false_alarm},
                 {"failed_setpoints", s.failed},
                 {"worst_difference_uT", s.worst_difference_uT},
                 {"worst_setpoint", or_null(s.worst_setpoint)},
                 {"transient_fraction", or_null(s.transient_fraction)},
                 {"transient_sigma", or_null(s.transient_sigma)}};
  nlohmann::json r = nlohmann::json::array();
  for (const auto& x : d.residual_structure)
    r.push_back({{"step_kind", to_string(x.step_kind)},
                 {"setpoints", x.setpoints},
                 {"rms_uT", x.rms_uT},
                 {"chi2", x.chi2},
                 {"dof", x.dof},
                 {"p", x.p}});
  o["residual_structure"] = r;
  o["warnings"] = warnings_json(d.warnings);
  nlohmann::json t = nlohmann::json::array();
  for (const auto& c : sensor.truth_checks)
    t.push_back({{"name", to_string(c.name)},
                 {"value", std::isfinite(c.value) ? nlohmann::json(c.value) : nlohmann::json(nullptr)},
                 {"threshold", c.threshold},
                 {"pass", c.pass}});
  o["truth_checks"] = sensor.truth ? t : nlohmann::json(nullptr);
  return o;
}

nlohmann::json run_diagnostics_json(const RunDiagnostics& d) {
  nlohmann::json o;
  nlohmann::json steps = nlohmann::json::array();
  for (const auto& a : d.ambient_steps.steps)
    steps.push_back({{"check_before", a.check_before},
                     {"check_after", a.check_after},
                     {"t_before_s", a.t_before_s},
                     {"t_after_s", a.t_after_s},
                     {"jump_uT", json_of(a.jump_uT)},
                     {"sigma_multiple", a.sigma_multiple}});
  o["ambient_steps"] = {{"checks", d.ambient_steps.n_checks},
                        {"threshold_sigma", d.ambient_steps.threshold_sigma},
                        {"difference_sigma_uT", json_of(d.ambient_steps.sigma_uT)},
                        {"steps", steps},
                        {"marked_setpoints", d.ambient_steps.affected_setpoints}};
  if (const auto& s = d.sensors_difference)
    o["sensors_difference"] = {{"sensors", {s->sensor_a, s->sensor_b}},
                               {"setpoints", s->setpoints},
                               {"mean_difference_uT", json_of(s->mean_difference_uT)},
                               {"rms_uT", s->rms_uT},
                               {"chi2", s->chi2},
                               {"dof", s->dof},
                               {"p", s->p}};
  else
    o["sensors_difference"] = nullptr;
  o["warnings"] = warnings_json(d.warnings);
  return o;
}

}  // namespace hh::reports
