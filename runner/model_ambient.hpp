// SPDX-License-Identifier: MIT
#pragma once
// `ambient = "model"` in a cage file: the Earth-field model (scenarios) evaluated for the cage (which does not
// depend on scenarios). Used by the runner and by every cage command.
#include <filesystem>

#include "cage/cage_config.hpp"

namespace hh::runner {

// The main field at the spec's place and date, (north, east, down) in µT.
[[nodiscard]] cage::NedFieldSource earth_field_source();

// parse/load + resolve_model_ambient with earth_field_source().
[[nodiscard]] cage::CageConfig load_cage_with_ambient(const std::filesystem::path& file);
void resolve_ambient(cage::CageConfig& config);

}  // namespace hh::runner
