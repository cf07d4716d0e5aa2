// SPDX-License-Identifier: MIT
#include "analysis/stated_cage.hpp"

#include <fmt/format.h>

#include "cage/cage_uncertainty.hpp"
#include "cage/supply_profile.hpp"
#include "common/eigen_toml.hpp"
#include "common/toml_config.hpp"

namespace hh::analysis {

StatedUncertainty parse_stated_uncertainty(const TomlSection& s, const Eigen::Matrix3d& C) {
  const cage::CageUncertainty c = cage::parse_cage_uncertainty(s, C);
  return {c.matrix_sigma_uT_per_A,           c.ambient_sigma_uT,
          c.current_gain_sigma_relative,     c.current_offset_sigma_A,
          c.current_polarity_offset_sigma_A, c.source};
}

std::optional<StatedCage> stated_cage(const RunRecord& run) {
  const auto text = run.meta_value(store::meta_key::cage_text);
  if (!text) return std::nullopt;
  return stated_cage_of_text(*text, run.meta_value(store::meta_key::cage_path).value_or("cage_text"));
}

std::optional<StatedCage> stated_cage_of_text(const std::string& text, const std::string& file) {
  const TomlDocument doc = TomlDocument::parse(text, file);
  const TomlSection root = doc.root();
  const auto coil = root.optional_section("coil");
  if (!coil || !coil->has("matrix_uT_per_A")) return std::nullopt;
  StatedCage c;
  c.coil_uT_per_A = matrix3_at(*coil, "matrix_uT_per_A");
  if (const auto axes = root.optional_section("axes")) {
    int relays = 0;
    for (int a = 0; a < 3; ++a) {
      const auto axis = axes->optional_section(std::string(1, "xyz"[a]));
      if (!axis) continue;
      // The read-back register has the set point's scale on the supported supplies: the same step.
      if (const auto* p = cage::builtin_profile(axis->string_or("profile", "")))
        c.supplies[std::size_t(a)].setpoint_step_A = c.supplies[std::size_t(a)].readback_step_A = p->current_step_A();
      c.supplies[std::size_t(a)].has_readback = true;
      relays += axis->string_or("polarity", "") == "relay";
    }
    c.offset_follows_polarity = relays == 3;
  }
  if (const auto u = root.optional_section("uncertainty"))
    c.uncertainty = parse_stated_uncertainty(*u, c.coil_uT_per_A);
  return c;
}

}  // namespace hh::analysis
