// SPDX-License-Identifier: MIT
#include "sensors/sim/sim_config.hpp"

#include <Eigen/LU>
#include <fmt/format.h>

#include "common/eigen_toml.hpp"

namespace hh::sensors::sim {
namespace {

void parse_mounting(const TomlSection& s, MountingParams& m) {
  if (s.has("mounting_rpy_deg")) {
    const auto rpy = s.vec3("mounting_rpy_deg");
    for (double a : rpy)
      if (std::abs(a) > 180.0) s.fail("mounting_rpy_deg", "angles must be within ±180 degrees");
    m.sensor_from_cage = sensor_from_cage_rpy_deg(rpy);
  }
  if (s.has("soft_iron")) {
    m.soft_iron = matrix3_at(s, "soft_iron");
    const double det = m.soft_iron.determinant();
    if (!(det > 0.1))
      s.fail("soft_iron", fmt::format("must be a near-identity matrix with determinant > 0.1, got {}", det));
  }
  if (s.has("hard_iron_uT")) m.hard_iron_uT = vector3_at(s, "hard_iron_uT");
}

// The keys of ChipImperfections and, in a [<chip>.population] table, of PopulationSpread.
void parse_imperfections(const TomlSection& s, ChipImperfections& i, PopulationSpread& pop) {
  if (s.has("position_m")) {
    i.position_m = vector3_at(s, "position_m");
    if (i.position_m.cwiseAbs().maxCoeff() > 5) s.fail("position_m", "must be within ±5 m of the cage centre");
  }
  if (s.has("quadratic_per_uT")) i.quadratic_per_uT = vector3_at(s, "quadratic_per_uT");
  if (s.has("cubic_per_uT2")) i.cubic_per_uT2 = vector3_at(s, "cubic_per_uT2");
  if (s.has("sensitivity_tempco_per_C")) i.sensitivity_tempco_per_C = vector3_at(s, "sensitivity_tempco_per_C");
  if (s.has("board_offset_tempco_uT_per_C")) i.offset_tempco_uT_per_C = vector3_at(s, "board_offset_tempco_uT_per_C");
  if (s.has("warmup_C")) i.temperature.warmup_C = s.number_in("warmup_C", -50.0, 50.0);
  if (s.has("warmup_tau_s")) i.temperature.warmup_tau_s = s.positive_number("warmup_tau_s");
  if (s.has("temperature_swing_C")) i.temperature.swing_C = s.number_in("temperature_swing_C", 0.0, 50.0);
  if (s.has("temperature_swing_period_s"))
    i.temperature.swing_period_s = s.positive_number("temperature_swing_period_s");
  if (s.has("flicker_corner_hz")) i.flicker_corner_hz = s.number_in("flicker_corner_hz", 0.0, 1000.0);
  if (s.has("sample_jitter_s")) i.sample_jitter_s = s.number_in("sample_jitter_s", 0.0, 0.1);
  if (const auto p = s.optional_section("population")) {
    if (p->has("sensitivity_sigma_relative"))
      pop.sensitivity_sigma_relative = p->number_in("sensitivity_sigma_relative", 0.0, 0.2);
    if (p->has("cross_axis_sigma")) pop.cross_axis_sigma = p->number_in("cross_axis_sigma", 0.0, 0.2);
    if (p->has("nonorthogonality_sigma_deg"))
      pop.nonorthogonality_sigma_deg = p->number_in("nonorthogonality_sigma_deg", 0.0, 10.0);
    if (p->has("mounting_sigma_deg")) pop.mounting_sigma_deg = p->number_in("mounting_sigma_deg", 0.0, 20.0);
    if (p->has("hard_iron_mean_uT")) pop.hard_iron_mean_uT = vector3_at(*p, "hard_iron_mean_uT");
    if (p->has("hard_iron_sigma_uT")) {
      pop.hard_iron_sigma_uT = vector3_at(*p, "hard_iron_sigma_uT");
      if (pop.hard_iron_sigma_uT.minCoeff() < 0) p->fail("hard_iron_sigma_uT", "must be >= 0");
    }
    if (p->has("linearity_fraction")) pop.linearity_fraction = p->number_in("linearity_fraction", 0.0, 0.1);
    if (p->has("linearity_range_uT")) pop.linearity_range_uT = p->positive_number("linearity_range_uT");
    if (p->has("sensitivity_tempco_sigma_per_C"))
      pop.sensitivity_tempco_sigma_per_C = p->number_in("sensitivity_tempco_sigma_per_C", 0.0, 0.01);
    if (p->has("board_offset_tempco_sigma_uT_per_C"))
      pop.offset_tempco_sigma_uT_per_C = p->number_in("board_offset_tempco_sigma_uT_per_C", 0.0, 10.0);
    if (p->has("seed")) pop.seed = static_cast<std::uint64_t>(p->integer_in("seed", 0, std::int64_t{1} << 62));
    p->reject_unknown();
  }
  if (const auto shift = s.optional_section("shift")) {
    if (shift->has("scale_ppm")) {
      i.shift_scale_ppm = vector3_at(*shift, "scale_ppm");
      if (i.shift_scale_ppm.cwiseAbs().maxCoeff() > 1e5) shift->fail("scale_ppm", "must be within ±100000 ppm");
    }
    if (shift->has("offset_uT")) {
      i.shift_offset_uT = vector3_at(*shift, "offset_uT");
      if (i.shift_offset_uT.cwiseAbs().maxCoeff() > 1000) shift->fail("offset_uT", "must be within ±1000 µT");
    }
    shift->reject_unknown();
  }
}

FaultPlan parse_fault_keys(const TomlSection& s, bool rm3100) {
  FaultPlan plan;
  if (s.has("fault")) {
    std::vector<std::string> choices{"none", "nack", "bus_stuck", "drdy_never", "frozen", "saturation"};
    choices.emplace_back(rm3100 ? "bist_fail" : "temperature_stuck");  // each chip's own
    plan.fault = *parse_fault(s.choice("fault", choices));
  }
  plan.from_s = s.number_or("fault_after_s", 0.0);
  if (plan.from_s < 0) s.fail("fault_after_s", "must be >= 0");
  return plan;
}

std::uint64_t parse_seed(const TomlSection& s, std::uint64_t fallback) {
  return static_cast<std::uint64_t>(s.has("seed") ? s.integer_in("seed", 0, std::int64_t{1} << 62)
                                                  : static_cast<std::int64_t>(fallback));
}

}  // namespace

void parse_mcp2221_section(const TomlSection& s, SimMcp2221Params& out) {
  if (s.has("report_round_trip_s")) out.report_round_trip_s = s.number_in("report_round_trip_s", 0.0, 1.0);
  if (s.has("serial_number")) out.serial_number = s.string("serial_number");
  const std::string fault = s.has("fault") ? s.choice("fault", {"none", "unplugged"}) : "none";
  const double after = s.number_or("fault_after_s", 0.0);
  if (after < 0) s.fail("fault_after_s", "must be >= 0");
  out.unplug_at_s = fault == "unplugged" ? after : -1.0;
  s.reject_unknown();
}

std::optional<Rm3100ModelParams> parse_rm3100_section(const TomlSection& s) {
  Rm3100ModelParams p = default_rm3100_params();
  const bool present = s.boolean_or("present", true);
  if (s.has("address")) p.address = static_cast<std::uint8_t>(s.integer_in("address", 0x20, 0x23));
  p.seed = parse_seed(s, p.seed);
  parse_mounting(s, p.mounting);
  if (s.has("noise_nT_at_cc200")) p.noise_nT_at_cc200 = s.number_in("noise_nT_at_cc200", 0.0, 10000.0);
  if (s.has("saturation_uT")) p.saturation_uT = s.number_in("saturation_uT", 1.0, 100000.0);
  if (s.has("temperature_C")) p.imperfections.temperature.start_C = s.number_in("temperature_C", -75.0, 125.0);
  if (s.has("temperature_drift_C_per_h"))
    p.imperfections.temperature.drift_C_per_h = s.number("temperature_drift_C_per_h");
  parse_imperfections(s, p.imperfections, p.population);
  p.fault = parse_fault_keys(s, true);
  s.reject_unknown();
  if (!present) return std::nullopt;
  return p;
}

std::optional<Mmc5983ModelParams> parse_mmc5983_section(const TomlSection& s) {
  Mmc5983ModelParams p = default_mmc5983_params();
  const bool present = s.boolean_or("present", true);
  p.seed = parse_seed(s, p.seed);
  parse_mounting(s, p.mounting);
  if (s.has("noise_nT_at_100Hz")) p.noise_nT_at_100Hz = s.number_in("noise_nT_at_100Hz", 0.0, 10000.0);
  if (s.has("bridge_offset_counts")) {
    p.bridge_offset_counts = vector3_at(s, "bridge_offset_counts");
    if (p.bridge_offset_counts.cwiseAbs().maxCoeff() > 65536)
      s.fail("bridge_offset_counts", "must be within ±65536 counts (±400 µT)");
  }
  if (s.has("offset_tempco_counts_per_C")) p.offset_tempco_counts_per_C = vector3_at(s, "offset_tempco_counts_per_C");
  if (s.has("temperature_C")) p.temperature_C = s.number_in("temperature_C", -75.0, 125.0);
  if (s.has("temperature_drift_C_per_h")) p.temperature_drift_C_per_h = s.number("temperature_drift_C_per_h");
  if (s.has("hysteresis_threshold_uT"))
    p.hysteresis_threshold_uT = s.number_in("hysteresis_threshold_uT", 0.0, 10000.0);
  if (s.has("hysteresis_offset_uT")) p.hysteresis_offset_uT = s.number_in("hysteresis_offset_uT", 0.0, 100.0);
  parse_imperfections(s, p.imperfections, p.population);
  p.fault = parse_fault_keys(s, false);
  s.reject_unknown();
  if (!present) return std::nullopt;
  return p;
}

void parse_field_section(const TomlSection& s, FieldConfig& out) {
  if (s.has("mode"))
    out.mode =
        s.choice("mode", {"fixed", "rotating"}) == "fixed" ? FieldConfig::Mode::fixed : FieldConfig::Mode::rotating;
  if (s.has("fixed_uT")) out.fixed_uT = vector3_at(s, "fixed_uT");
  if (s.has("magnitude_uT")) out.magnitude_uT = s.number_in("magnitude_uT", 0.0, 10000.0);
  if (s.has("period_s")) out.period_s = s.positive_number("period_s");
  if (s.has("turns")) out.turns = s.number_in("turns", 0.0, 1e6);
  s.reject_unknown();
}

SensorSimConfig parse_sensor_sim_config(const TomlSection& root) {
  SensorSimConfig c;
  if (const auto s = root.optional_section("mcp2221")) parse_mcp2221_section(*s, c.mcp2221);
  if (const auto s = root.optional_section("rm3100")) c.rm3100 = parse_rm3100_section(*s);
  if (const auto s = root.optional_section("mmc5983")) c.mmc5983 = parse_mmc5983_section(*s);
  if (const auto s = root.optional_section("field")) parse_field_section(*s, c.field);
  return c;
}

void apply_seed(SensorSimConfig& config, std::uint64_t seed) {
  // A population draws its chip from a generator of its own, so the chips' noise stays as it was.
  if (config.rm3100) {
    config.rm3100->seed = 2 * seed + 1;
    if (config.rm3100->population.any()) {
      const std::uint64_t draw =
          config.rm3100->population.seed ? 2 * *config.rm3100->population.seed + 1 : config.rm3100->seed;
      std::mt19937_64 rng(draw ^ 0xC41B5EEDull);
      draw_chip(config.rm3100->population, rng, config.rm3100->mounting, config.rm3100->imperfections);
    }
  }
  if (config.mmc5983) {
    config.mmc5983->seed = 2 * seed + 2;
    if (config.mmc5983->population.any()) {
      const std::uint64_t draw =
          config.mmc5983->population.seed ? 2 * *config.mmc5983->population.seed + 2 : config.mmc5983->seed;
      std::mt19937_64 rng(draw ^ 0xC41B5EEDull);
      draw_chip(config.mmc5983->population, rng, config.mmc5983->mounting, config.mmc5983->imperfections);
    }
  }
}

FieldSource make_field_source(const FieldConfig& config) {
  if (config.mode == FieldConfig::Mode::fixed) return fixed_field(config.fixed_uT);
  return rotating_field(config.magnitude_uT, config.period_s, config.turns);
}

}  // namespace hh::sensors::sim
