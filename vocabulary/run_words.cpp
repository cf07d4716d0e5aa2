// SPDX-License-Identifier: MIT
#include "vocabulary/run_words.hpp"

#include "vocabulary/word_table.hpp"

namespace hh {
namespace {
using vocabulary_detail::WordTable;
constexpr WordTable<SetpointRole, 5> kRoles{{{SetpointRole::fit, "fit"},
                                             {SetpointRole::holdout, "holdout"},
                                             {SetpointRole::check, "check"},
                                             {SetpointRole::ambient, "ambient"},
                                             {SetpointRole::orbit, "orbit"}}};
constexpr WordTable<StepKind, 7> kStepKindTexts{{{StepKind::null_field, "null"},
                                                 {StepKind::setpoints, "setpoints"},
                                                 {StepKind::sphere_sweep, "sphere_sweep"},
                                                 {StepKind::magnitude_steps, "magnitude_steps"},
                                                 {StepKind::axis_sweeps, "axis_sweeps"},
                                                 {StepKind::orbit_replay, "orbit_replay"},
                                                 {StepKind::ambient_check, "ambient_check"}}};
constexpr WordTable<RunMode, 2> kModes{{{RunMode::sim, "sim"}, {RunMode::lab, "lab"}}};
constexpr WordTable<RunStatus, 4> kStatuses{{{RunStatus::running, "running"},
                                             {RunStatus::complete, "complete"},
                                             {RunStatus::interrupted, "interrupted"},
                                             {RunStatus::failed, "failed"}}};
}  // namespace

const char* to_string(SetpointRole role) { return vocabulary_detail::text_of(kRoles, role); }
std::optional<SetpointRole> parse_setpoint_role(std::string_view text) {
  return vocabulary_detail::word_of(kRoles, text);
}
const char* to_string(StepKind kind) { return vocabulary_detail::text_of(kStepKindTexts, kind); }
std::optional<StepKind> parse_step_kind(std::string_view text) {
  return vocabulary_detail::word_of(kStepKindTexts, text);
}
const char* to_string(RunMode mode) { return vocabulary_detail::text_of(kModes, mode); }
std::optional<RunMode> parse_run_mode(std::string_view text) { return vocabulary_detail::word_of(kModes, text); }
const char* to_string(RunStatus status) { return vocabulary_detail::text_of(kStatuses, status); }
std::optional<RunStatus> parse_run_status(std::string_view text) {
  return vocabulary_detail::word_of(kStatuses, text);
}

}  // namespace hh
