// SPDX-License-Identifier: MIT
#pragma once
// The simulated satellite's own sources ([disturbance.CHANNEL] of a simulation config) driven by the simulated
// cage's auxiliary supplies ([auxiliary.CHANNEL] of the cage file, served on the gateway's units 20, 21, ...):
// each supply's true current drives every source of the channel of the same name, and every chip then sees their
// field at its own position added to the cage's.
#include <optional>
#include <vector>

#include "cage/cage_config.hpp"
#include "cage/sim/simulated_cage.hpp"
#include "sensors/sim/disturbance_sources.hpp"

namespace hh::runner {

// nullopt when the simulation has no sources. A source whose channel no [auxiliary] table of the cage drives is
// refused (hh::InputError naming the simulation file and the cage file); an auxiliary channel without a source
// makes no field (a heater whose loop is not modelled). The returned board shares its state with the listener
// installed on `sim`; wrap the chips' field map with it.
[[nodiscard]] std::optional<sensors::sim::DisturbanceBoard> couple_disturbances(
    const cage::CageConfig& cage, const std::vector<sensors::sim::DisturbanceSource>& sources,
    const std::string& sim_file, cage::sim::SimulatedCage& sim);

}  // namespace hh::runner
