// SPDX-License-Identifier: MIT
#include "store/vocabulary.hpp"

#include <array>
#include <utility>

namespace hh::store {
namespace {

template <typename E, std::size_t N>
const char* name_of(const std::array<std::pair<E, const char*>, N>& table, E value) {
  for (const auto& [e, name] : table)
    if (e == value) return name;
  return "?";  // unreachable: every enumerator is in its table
}

template <typename E, std::size_t N>
std::optional<E> value_of(const std::array<std::pair<E, const char*>, N>& table, std::string_view text) {
  for (const auto& [e, name] : table)
    if (text == name) return e;
  return std::nullopt;
}

constexpr std::array<std::pair<SetpointRole, const char*>, 5> kRoles{{{SetpointRole::fit, "fit"},
                                                                      {SetpointRole::holdout, "holdout"},
                                                                      {SetpointRole::check, "check"},
                                                                      {SetpointRole::ambient, "ambient"},
                                                                      {SetpointRole::orbit, "orbit"}}};
constexpr std::array<std::pair<StepKind, const char*>, 7> kStepKinds{{{StepKind::null_field, "null"},
                                                                      {StepKind::setpoints, "setpoints"},
                                                                      {StepKind::sphere_sweep, "sphere_sweep"},
                                                                      {StepKind::magnitude_steps, "magnitude_steps"},
                                                                      {StepKind::axis_sweeps, "axis_sweeps"},
                                                                      {StepKind::orbit_replay, "orbit_replay"},
                                                                      {StepKind::ambient_check, "ambient_check"}}};
constexpr std::array<std::pair<RunStatus, const char*>, 4> kStatuses{{{RunStatus::running, "running"},
                                                                      {RunStatus::complete, "complete"},
                                                                      {RunStatus::interrupted, "interrupted"},
                                                                      {RunStatus::failed, "failed"}}};
constexpr std::array<std::pair<Verdict, const char*>, 4> kVerdicts{{{Verdict::pass, "pass"},
                                                                    {Verdict::fail, "fail"},
                                                                    {Verdict::incomplete, "incomplete"},
                                                                    {Verdict::no_thresholds, "no thresholds"}}};
constexpr std::array<std::pair<CalibrationKind, const char*>, 5> kCalibrations{
    {{CalibrationKind::diagonal, "diagonal"},
     {CalibrationKind::full, "full"},
     {CalibrationKind::known_magnitude, "known_magnitude"},
     {CalibrationKind::vector, "vector"},
     {CalibrationKind::joint, "joint"}}};

}  // namespace

const char* to_string(SetpointRole role) { return name_of(kRoles, role); }
std::optional<SetpointRole> parse_setpoint_role(std::string_view text) { return value_of(kRoles, text); }

const char* to_string(StepKind kind) { return name_of(kStepKinds, kind); }
std::optional<StepKind> parse_step_kind(std::string_view text) { return value_of(kStepKinds, text); }

const char* to_string(RunStatus status) { return name_of(kStatuses, status); }
std::optional<RunStatus> parse_run_status(std::string_view text) { return value_of(kStatuses, text); }

const char* to_string(Verdict verdict) { return name_of(kVerdicts, verdict); }
std::optional<Verdict> parse_verdict(std::string_view text) { return value_of(kVerdicts, text); }

const char* to_string(CalibrationKind kind) { return name_of(kCalibrations, kind); }
std::optional<CalibrationKind> parse_calibration_kind(std::string_view text) { return value_of(kCalibrations, text); }
bool has_absolute_scale(CalibrationKind kind) {
  return kind == CalibrationKind::known_magnitude || kind == CalibrationKind::vector ||
         kind == CalibrationKind::joint;
}

namespace meta_key {
std::string sensor_description(std::string_view sensor) { return "sensor." + std::string(sensor) + ".description"; }
std::string sensor_settings(std::string_view sensor) { return "sensor." + std::string(sensor) + ".settings"; }
}  // namespace meta_key

}  // namespace hh::store
