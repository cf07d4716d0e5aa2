// SPDX-License-Identifier: MIT
#pragma once
// JSON forms of settings, flags and samples, for the run store and for `--json` outputs. Field names match
// the struct members; units are in the names.
#include <nlohmann/json.hpp>

#include "sensors/sample.hpp"

namespace hh::sensors {

void to_json(nlohmann::json& j, const Rm3100Settings& s);
void to_json(nlohmann::json& j, const Mmc5983Settings& s);
void to_json(nlohmann::json& j, const SensorSettings& s);  // adds "sensor": "rm3100" | "mmc5983"
void to_json(nlohmann::json& j, const SampleFlags& f);
void to_json(nlohmann::json& j, const Sample& s);

}  // namespace hh::sensors
