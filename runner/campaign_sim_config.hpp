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

// The simulated cage's parameters from the [cage] section of a simulation config (`harness sim`, `harness
// characterize --reference sim`); the file's other sections belong to other components and are not read.
// No file or no [cage] section: the defaults.
[[nodiscard]] cage::sim::SimParameters load_sim_cage_parameters(const std::optional<std::filesystem::path>& file);

// The magnetometer bench alone (`harness sensors ... --sim`): [rm3100], [mmc5983], [mcp2221] and [field] (the
// field the chips sense without a cage); a [cage] section is allowed and ignored, so one file serves both.
// Anything else is refused with file:line. No file: the defaults.
[[nodiscard]] CampaignSimConfig load_bench_sim_config(const std::optional<std::filesystem::path>& file);

}  // namespace hh::runner
