// SPDX-License-Identifier: MIT
#pragma once
// The words a run is recorded in: set-point roles, step kinds, run status, verdicts, calibration kinds and the
// run_meta keys. run.sqlite and results.json keep the text forms (to_string); code compares the enums. Each
// parse_* returns std::nullopt for a text it does not know; required() turns that into an hh::InputError that
// names where the text came from.
#include <optional>
#include <string>
#include <string_view>

#include "common/errors.hpp"

namespace hh::store {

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
  null_field,
  setpoints,
  sphere_sweep,
  magnitude_steps,
  axis_sweeps,
  orbit_replay,
  ambient_check
};
[[nodiscard]] const char* to_string(StepKind kind);  // null_field is "null"
[[nodiscard]] std::optional<StepKind> parse_step_kind(std::string_view text);

// run_meta "status".
enum class RunStatus { running, complete, interrupted, failed };
[[nodiscard]] const char* to_string(RunStatus status);
[[nodiscard]] std::optional<RunStatus> parse_run_status(std::string_view text);

// A sensor's or a run's verdict.
enum class Verdict {
  pass,
  fail,
  incomplete,     // the run did not complete: never a pass
  no_thresholds,  // nothing to judge against ("no thresholds")
};
[[nodiscard]] const char* to_string(Verdict verdict);
[[nodiscard]] std::optional<Verdict> parse_verdict(std::string_view text);

// The calibrations the analysis fits per sensor (the names in results.json and in scenario thresholds).
enum class CalibrationKind {
  diagonal,         // the diagonal ellipsoid method of Hu et al. 2019
  full,             // ellipsoid with cross terms
  known_magnitude,  // ellipsoid with H0 held at the commanded |B|
  vector,           // raw = K·B_cmd + b against the commanded vectors
  joint,            // cage and sensors fitted together against a scalar reference (runs with one)
};
inline constexpr CalibrationKind kCalibrationKinds[] = {CalibrationKind::diagonal, CalibrationKind::full,
                                                        CalibrationKind::known_magnitude, CalibrationKind::vector,
                                                        CalibrationKind::joint};
[[nodiscard]] const char* to_string(CalibrationKind kind);
[[nodiscard]] std::optional<CalibrationKind> parse_calibration_kind(std::string_view text);
// Models with an absolute scale (known_magnitude, vector); the others know only the shape.
[[nodiscard]] bool has_absolute_scale(CalibrationKind kind);

// The parsed value, or hh::InputError "<where>: unknown <what> '<text>'".
template <typename E>
E required(std::optional<E> value, std::string_view where, std::string_view what, std::string_view text) {
  if (!value)
    throw InputError(std::string(where) + ": unknown " + std::string(what) + " '" + std::string(text) + "'");
  return *value;
}

// Keys of the run_meta table (schema in the README, "Run store").
namespace meta_key {
inline constexpr std::string_view schema_version = "schema_version";
inline constexpr std::string_view status = "status";  // RunStatus
inline constexpr std::string_view scenario_name = "scenario_name";
inline constexpr std::string_view scenario_description = "scenario_description";
inline constexpr std::string_view scenario_path = "scenario_path";
inline constexpr std::string_view scenario_text = "scenario_text";
inline constexpr std::string_view scenario_sha256 = "scenario_sha256";
inline constexpr std::string_view cage_path = "cage_path";
inline constexpr std::string_view cage_text = "cage_text";
inline constexpr std::string_view cage_sha256 = "cage_sha256";
inline constexpr std::string_view mode = "mode";  // sim, lab
inline constexpr std::string_view realtime = "realtime";
inline constexpr std::string_view seed = "seed";
inline constexpr std::string_view sim_config_path = "sim_config_path";
inline constexpr std::string_view sim_config_text = "sim_config_text";
inline constexpr std::string_view sim_config_sha256 = "sim_config_sha256";
inline constexpr std::string_view sim_profile = "sim_profile";                // ideal, realistic, harsh, file
inline constexpr std::string_view sim_profile_sha256 = "sim_profile_sha256";  // of the profile's text
inline constexpr std::string_view software_version = "software_version";
inline constexpr std::string_view git_revision = "git_revision";
inline constexpr std::string_view magnetic_model = "magnetic_model";
inline constexpr std::string_view magnetic_model_epoch = "magnetic_model_epoch";
inline constexpr std::string_view setpoints_planned = "setpoints_planned";
inline constexpr std::string_view thresholds = "thresholds";  // JSON, per sensor
// The scenario's mains frequency (Hz; "0": none), which set the sample instants; absent in older runs.
inline constexpr std::string_view mains_hz = "mains_hz";
inline constexpr std::string_view started_utc = "started_utc";
inline constexpr std::string_view ended_utc = "ended_utc";
inline constexpr std::string_view sessions = "sessions";
// Runs with a scalar reference ([campaign.reference]): its connection spec as used, the instrument's name, its
// stated σ of one reading (µT), its own relative calibration σ, and the readings averaged per set point.
inline constexpr std::string_view reference_connection = "reference_connection";
inline constexpr std::string_view reference_name = "reference_name";
inline constexpr std::string_view reference_stated_sigma_uT = "reference_stated_sigma_uT";
inline constexpr std::string_view reference_scale_sigma = "reference_scale_sigma";
inline constexpr std::string_view reference_readings = "reference_readings";
// Runs with a cage: the coil supplies as identified at run start, JSON [{axis, name (the profile), model, model_code,
// detail}] (detail: serial number and firmware where the supply's profile reads them). Absent in older run stores.
inline constexpr std::string_view supplies = "supplies";
// "sensor.<name>.description" and "sensor.<name>.settings" (JSON).
[[nodiscard]] std::string sensor_description(std::string_view sensor);
[[nodiscard]] std::string sensor_settings(std::string_view sensor);
}  // namespace meta_key

}  // namespace hh::store
