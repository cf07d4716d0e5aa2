// SPDX-License-Identifier: MIT
#pragma once
// The words a run is recorded in: the run_meta keys as constants, and the vocabulary the tables store (set-point
// roles, step kinds, run status, verdicts, calibration models; vocabulary/). run.sqlite and results.json keep
// the text forms (to_string); code compares the enums. Each parse_* returns std::nullopt for a text it does not
// know; hh::required() (common/errors.hpp) turns that into an hh::InputError that names where the text came from.
#include <string>
#include <string_view>

#include "common/errors.hpp"
#include "vocabulary/model.hpp"
#include "vocabulary/run_words.hpp"
#include "vocabulary/verdict.hpp"

namespace hh::store {

// The words under the names the store has always given them (they are hh::'s, vocabulary/).
using hh::RunStatus;
using hh::SetpointRole;
using hh::StepKind;
using hh::Verdict;
using CalibrationKind = hh::Model;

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
// "sensor.<name>.description" ("<CHIP> at <address> on <bus>"), "sensor.<name>.settings" (JSON) and
// "sensor.<name>.bridge" (the bus it is on: the MCP2221A and its serial, or the i2c-dev device; absent in run stores
// recorded before it, whose description names it).
[[nodiscard]] std::string sensor_description(std::string_view sensor);
[[nodiscard]] std::string sensor_settings(std::string_view sensor);
[[nodiscard]] std::string sensor_bridge(std::string_view sensor);
}  // namespace meta_key

}  // namespace hh::store
