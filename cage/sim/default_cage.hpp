// SPDX-License-Identifier: MIT
#pragma once
// The default simulated cage (cage/examples/sim.toml), compiled in so that `harness sim` and `--sim` runs work
// from any directory.
#include <string_view>

#include "cage/cage_config.hpp"

namespace hh::cage::sim {

inline constexpr std::string_view default_cage_name = "cage/examples/sim.toml";
[[nodiscard]] std::string_view default_cage_toml();
[[nodiscard]] CageConfig default_cage_config();

}  // namespace hh::cage::sim
