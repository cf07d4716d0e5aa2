// SPDX-License-Identifier: MIT
#include "analysis/stated_cage.hpp"

#include "cage/cage_config.hpp"
#include "common/toml_config.hpp"

namespace hh::analysis {

std::optional<StatedCage> stated_cage(const RunRecord& run) {
  const auto text = run.meta_value(store::meta_key::cage_text);
  if (!text) return std::nullopt;
  return stated_cage_of_text(*text, run.meta_value(store::meta_key::cage_path).value_or("cage_text"));
}

std::optional<StatedCage> stated_cage_of_text(const std::string& text, const std::string& file) {
  const cage::CageConfig config = cage::parse_cage_config(TomlDocument::parse(text, file));
  StatedCage c;
  c.coil_uT_per_A = config.coil_matrix_uT_per_A;
  int relays = 0;
  for (std::size_t a = 0; a < 3; ++a) {
    // The read-back register has the set point's scale on the supported supplies: the same step.
    c.supplies[a].setpoint_step_A = c.supplies[a].readback_step_A = config.axes[a].profile.current_step_A();
    c.supplies[a].has_readback = true;
    relays += config.axes[a].polarity == cage::PolarityMethod::relay;
  }
  c.offset_follows_polarity = relays == 3;
  c.uncertainty = config.uncertainty;
  return c;
}

}  // namespace hh::analysis
