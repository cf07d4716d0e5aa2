// SPDX-License-Identifier: MIT
#pragma once
// What was measured with what: each sensor's identity and settings as recorded at run start (run_meta
// sensor.NAME.description and sensor.NAME.settings: chip, I2C address, bridge and its serial, cycle count or
// bandwidth, SET/RESET) and the coil supplies' identities (run_meta "supplies": model, model code, serial and
// firmware where the profile reads them). Run stores from before "supplies" was recorded show it as not
// recorded.
#include <string>

#include <nlohmann/json.hpp>

#include "analysis/run_record.hpp"

namespace hh::reports {

// results.json sensors.NAME.identity: {description, chip, address, bridge, settings}; null fields when the run
// store does not hold them.
[[nodiscard]] nlohmann::json sensor_identity_json(const analysis::RunRecord& record, const std::string& sensor);
// results.json run.supplies: the run_meta array as recorded, or null.
[[nodiscard]] nlohmann::json supplies_json(const analysis::RunRecord& record);

// A table of the sensor's identity and settings.
[[nodiscard]] std::string sensor_identity_table(const analysis::RunRecord& record, const std::string& sensor);
// A table of the three supplies (for the provenance section).
[[nodiscard]] std::string supplies_table(const analysis::RunRecord& record);

}  // namespace hh::reports
