#pragma once
// The one `--sim-config` file of a simulated campaign: [cage] (the simulated cage's truth: coil-matrix and
// ambient errors, drift, supply errors; cage/sim/sim_parameters.hpp), [rm3100], [mmc5983] and [mcp2221]
// (the chips and the bridge; sensors/sim/sim_config.hpp). Every key is optional; no file means defaults.
#include <filesystem>
#include <optional>
#include <string>

#include "cage/sim/sim_parameters.hpp"
#include "sensors/sim/sim_config.hpp"

namespace hh::runner {

struct CampaignSimConfig {
  cage::sim::SimParameters cage;
  sensors::sim::SensorSimConfig sensors;
  std::string file;  // "" when defaults
  std::string text;  // the file as read ("" when defaults)
};

// Reads the file (hh::InputError with file:line for unknown sections or keys, bad values).
[[nodiscard]] CampaignSimConfig load_campaign_sim_config(const std::optional<std::filesystem::path>& file);
[[nodiscard]] CampaignSimConfig parse_campaign_sim_config(const std::string& text, const std::string& file);

}  // namespace hh::runner
