// SPDX-License-Identifier: MIT
#pragma once
// The words a campaign's set points and its run are recorded in: set-point roles, step kinds and the run's
// mode and status. run.sqlite and results.json keep the text forms; code compares the enums.
#include <optional>
#include <string_view>

namespace hh {

// What a set point is for in the analysis.
enum class SetpointRole {
  fit,      // sphere-sweep point the calibrations are fitted on
  holdout,  // sphere-sweep point kept out of every fit, for scoring
  check,    // a commanded field that is scored but never fitted (setpoints, magnitude_steps, axis_sweeps)
  ambient,  // coils off: the field is the ambient (drift checks)
  orbit,    // one point of an orbit replay
};
[[nodiscard]] const char* to_string(SetpointRole role);
[[nodiscard]] std::optional<SetpointRole> parse_setpoint_role(std::string_view text);

// The scenario step a set point came from.
enum class StepKind {
  null_field,  // "null"
  setpoints,
  sphere_sweep,
  magnitude_steps,
  axis_sweeps,
  orbit_replay,
  ambient_check
};
inline constexpr StepKind kStepKinds[] = {StepKind::null_field,      StepKind::setpoints,   StepKind::sphere_sweep,
                                          StepKind::magnitude_steps, StepKind::axis_sweeps, StepKind::orbit_replay,
                                          StepKind::ambient_check};
[[nodiscard]] const char* to_string(StepKind kind);
[[nodiscard]] std::optional<StepKind> parse_step_kind(std::string_view text);

// run_meta "mode": against the simulated twin or the lab's hardware.
enum class RunMode { sim, lab };
[[nodiscard]] const char* to_string(RunMode mode);
[[nodiscard]] std::optional<RunMode> parse_run_mode(std::string_view text);

// run_meta "status".
enum class RunStatus { running, complete, interrupted, failed };
[[nodiscard]] const char* to_string(RunStatus status);
[[nodiscard]] std::optional<RunStatus> parse_run_status(std::string_view text);

}  // namespace hh
