// SPDX-License-Identifier: MIT
#pragma once
// The one simulation configuration of a simulated campaign: [cage] (the simulated cage's truth: coil-matrix
// and ambient errors, drift, supply errors; cage/sim/sim_parameters.hpp), [rm3100], [mmc5983] and [mcp2221]
// (the chips and the bridge; sensors/sim/sim_config.hpp). It comes from a named profile compiled in from
// scenarios/sim/NAME.toml (ideal, realistic, harsh; `--sim` alone uses realistic) or from a file
// (`--sim-config FILE`). Every key is optional; an empty text means the built-in defaults (= ideal).
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cage/sim/sim_parameters.hpp"
#include "sensors/sim/disturbance_sources.hpp"
#include "sensors/sim/sim_config.hpp"

namespace hh::runner {

inline constexpr std::string_view default_sim_profile = "realistic";

struct CampaignSimConfig {
  cage::sim::SimParameters cage;
  sensors::sim::SensorSimConfig sensors;
  // The satellite's own sources, [disturbance.CHANNEL]: driven by the cage file's [auxiliary.CHANNEL] supplies.
  std::vector<sensors::sim::DisturbanceSource> disturbances;
  std::string profile;  // the profile's name, "file" for --sim-config, "" for the built-in defaults
  std::string file;     // "" when defaults; scenarios/sim/NAME.toml for a profile
  std::string text;     // the file as read ("" when defaults)
};

struct SimProfileText {
  std::string_view name;
  std::string_view text;
};
// The compiled-in profiles, in order ideal, realistic, harsh.
[[nodiscard]] const std::vector<SimProfileText>& sim_profiles();

// Reads the file (hh::InputError with file:line for unknown sections or keys, bad values).
[[nodiscard]] CampaignSimConfig load_campaign_sim_config(const std::optional<std::filesystem::path>& file);
[[nodiscard]] CampaignSimConfig parse_campaign_sim_config(const std::string& text, const std::string& file);
// A compiled-in profile by name (hh::InputError naming the known ones otherwise).
[[nodiscard]] CampaignSimConfig load_sim_profile(std::string_view name);
// What `--sim [--sim-profile NAME | --sim-config FILE]` asks for: the file, else the profile, else realistic.
// Both at once is refused.
[[nodiscard]] CampaignSimConfig choose_campaign_sim_config(const std::optional<std::filesystem::path>& file,
                                                           const std::optional<std::string>& profile);

// The simulated cage's parameters from the [cage] section of a simulation config (`harness sim`, `harness
// characterize --reference sim`); the file's other sections belong to other components and are not read.
// No file or no [cage] section: the defaults.
[[nodiscard]] cage::sim::SimParameters load_sim_cage_parameters(const std::optional<std::filesystem::path>& file);
// The same from a compiled-in profile's [cage] section (`--sim-profile NAME`); hh::InputError for an unknown name.
[[nodiscard]] cage::sim::SimParameters load_sim_cage_parameters(std::string_view profile);

// The magnetometer bench alone (`harness sensors ... --sim`): [rm3100], [mmc5983], [mcp2221] and [field] (the
// field the chips sense without a cage); a [cage] section is allowed and ignored, so one file serves both.
// Anything else is refused with file:line. No file: the defaults.
[[nodiscard]] CampaignSimConfig load_bench_sim_config(const std::optional<std::filesystem::path>& file);
// The bench from a compiled-in profile (`harness sensors ... --sim --sim-profile NAME`): its chips; the field
// the chips sense is the default one.
[[nodiscard]] CampaignSimConfig load_bench_sim_profile(std::string_view profile);

}  // namespace hh::runner
