// SPDX-License-Identifier: MIT
#include "harness/command_registry.hpp"

namespace hh::cli {

const Action* CommandRegistry::chosen() const {
  const Action* best = nullptr;
  int best_depth = -1;
  for (const auto& [command, action] : commands_) {
    if (!command->parsed()) continue;
    int depth = 0;
    for (const CLI::App* p = command->get_parent(); p; p = p->get_parent()) ++depth;
    if (depth > best_depth) {
      best = &action;
      best_depth = depth;
    }
  }
  return best;
}

}  // namespace hh::cli
