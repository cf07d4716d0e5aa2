// SPDX-License-Identifier: MIT
#pragma once
// The sensor part of a simulation config (TOML). Each section has its own parser taking an hh::TomlSection,
// so the campaign's one `--sim-config` file can hold [rm3100], [mmc5983], [mcp2221] (and [field] for
// standalone use) next to other components' sections. Every key is optional (defaults resemble the real
// chips); unknown keys and bad values are refused with file:line (hh::InputError).
//
//   [mcp2221]  report_round_trip_s, serial_number, fault ("none" | "unplugged"), fault_after_s
//   [rm3100]   present, address, seed, mounting_rpy_deg, soft_iron, hard_iron_uT, noise_nT_at_cc200,
//              saturation_uT, temperature_C, temperature_drift_C_per_h, fault, fault_after_s
//   [mmc5983]  present, seed, mounting_rpy_deg, soft_iron, hard_iron_uT, noise_nT_at_100Hz,
//              bridge_offset_counts, offset_tempco_counts_per_C, temperature_C, temperature_drift_C_per_h,
//              hysteresis_threshold_uT, hysteresis_offset_uT, fault, fault_after_s
//   both chips also: position_m, quadratic_per_uT, cubic_per_uT2, sensitivity_tempco_per_C,
//              board_offset_tempco_uT_per_C, warmup_C, warmup_tau_s, temperature_swing_C,
//              temperature_swing_period_s, flicker_corner_hz, sample_jitter_s, and a [<chip>.population]
//              table: sensitivity_sigma_relative, cross_axis_sigma, nonorthogonality_sigma_deg,
//              mounting_sigma_deg, hard_iron_mean_uT, hard_iron_sigma_uT, linearity_fraction,
//              linearity_range_uT, sensitivity_tempco_sigma_per_C, board_offset_tempco_sigma_uT_per_C, seed;
//              a [<chip>.shift] table: scale_ppm, offset_uT (docs/simulation.md gives each one's unit and meaning)
//   [field]    mode ("fixed" | "rotating"), fixed_uT, magnitude_uT, period_s, turns
// fault is one of none, nack, bus_stuck, drdy_never, frozen, saturation (and bist_fail for the RM3100,
// temperature_stuck for the MMC5983MA).
#include <optional>

#include "common/toml_config.hpp"
#include "sensors/sim/field_source.hpp"
#include "sensors/sim/mmc5983_model.hpp"
#include "sensors/sim/rm3100_model.hpp"
#include "sensors/sim/sim_mcp2221.hpp"

namespace hh::sensors::sim {

struct FieldConfig {
  enum class Mode { fixed, rotating };
  Mode mode = Mode::rotating;
  Eigen::Vector3d fixed_uT{18.0, -4.0, -42.0};  // a mid-latitude Earth field, in the cage frame
  double magnitude_uT = 50.0;
  double period_s = 120.0;  // one sweep from +Z to −Z and back
  double turns = 12.0;      // azimuth turns per sweep
};

struct SensorSimConfig {
  SimMcp2221Params mcp2221;
  std::optional<Rm3100ModelParams> rm3100 = default_rm3100_params();  // nullopt: not on the bus
  std::optional<Mmc5983ModelParams> mmc5983 = default_mmc5983_params();
  FieldConfig field;
};

// Each fills `out` from the keys present (the others keep their values) and rejects unknown keys.
void parse_mcp2221_section(const TomlSection& section, SimMcp2221Params& out);
// Returns nullopt when the section says `present = false`.
[[nodiscard]] std::optional<Rm3100ModelParams> parse_rm3100_section(const TomlSection& section);
[[nodiscard]] std::optional<Mmc5983ModelParams> parse_mmc5983_section(const TomlSection& section);
void parse_field_section(const TomlSection& section, FieldConfig& out);

// Reads whichever of the four sections `root` has; other tables/keys of `root` are left to their owners.
[[nodiscard]] SensorSimConfig parse_sensor_sim_config(const TomlSection& root);

// Seeds both chip models from one run seed (RM3100 2·seed+1, MMC5983MA 2·seed+2) and, for a chip with a
// population spread, draws that chip (its truth then records the draw).
void apply_seed(SensorSimConfig& config, std::uint64_t seed);

[[nodiscard]] FieldSource make_field_source(const FieldConfig& config);

}  // namespace hh::sensors::sim
