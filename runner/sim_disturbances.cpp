// SPDX-License-Identifier: MIT
#include "runner/sim_disturbances.hpp"

#include <set>

#include <fmt/format.h>

#include "common/errors.hpp"

namespace hh::runner {

std::optional<sensors::sim::DisturbanceBoard> couple_disturbances(
    const cage::CageConfig& cage, const std::vector<sensors::sim::DisturbanceSource>& sources,
    const std::string& sim_file, cage::sim::SimulatedCage& sim) {
  if (sources.empty()) return std::nullopt;
  std::set<std::string> driven;
  for (const auto& source : sources) {
    bool found = false;
    for (const auto& x : cage.auxiliary) found = found || x.name == source.channel;
    if (!found)
      throw InputError(fmt::format(
          "{}: [disturbance.{}]: no [auxiliary.{}] of the cage file {} drives it (the "
          "channel names must match)",
          sim_file.empty() ? "the simulation config" : sim_file, source.channel, source.channel, cage.file));
    driven.insert(source.channel);
  }
  sensors::sim::DisturbanceBoard board(sources);
  std::vector<std::string> names;
  for (const auto& x : cage.auxiliary) names.push_back(driven.count(x.name) ? x.name : std::string());
  // The listener shares the board's state; it runs on the simulator's server thread under the physics' lock and
  // takes only the board's own.
  sim.set_auxiliary_listener([board, names](int k, double current_A) mutable {
    const std::string& channel = names[static_cast<std::size_t>(k)];
    if (!channel.empty()) board.set_current(channel, current_A);
  });
  return board;
}

}  // namespace hh::runner
