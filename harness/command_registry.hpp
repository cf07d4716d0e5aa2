// SPDX-License-Identifier: MIT
#pragma once
// Each subcommand lives in its own file and adds itself to the CLI through a CommandRegistry. After parsing,
// main() runs the action of the subcommand that was chosen and maps exceptions to exit codes.
#include <functional>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

namespace hh::cli {

// Returns the process exit code (harness/exit_codes.hpp).
using Action = std::function<int()>;

class CommandRegistry {
 public:
  void add(CLI::App* command, Action action) { commands_.emplace_back(command, std::move(action)); }
  // The action of the most deeply nested subcommand that was parsed, or nullptr.
  [[nodiscard]] const Action* chosen() const;

 private:
  std::vector<std::pair<CLI::App*, Action>> commands_;
};

// One function per subcommand family; each defined in its own <name>_command.cpp.
void add_calibrate_command(CLI::App& app, CommandRegistry& registry);
void add_apply_command(CLI::App& app, CommandRegistry& registry);
// calibration export.
void add_calibration_command(CLI::App& app, CommandRegistry& registry);
void add_field_command(CLI::App& app, CommandRegistry& registry);
void add_orbit_command(CLI::App& app, CommandRegistry& registry);
void add_sensors_command(CLI::App& app, CommandRegistry& registry);
void add_cage_command(CLI::App& app, CommandRegistry& registry);
void add_doctor_command(CLI::App& app, CommandRegistry& registry);
void add_characterize_command(CLI::App& app, CommandRegistry& registry);
void add_sim_command(CLI::App& app, CommandRegistry& registry);
void add_plan_command(CLI::App& app, CommandRegistry& registry);
void add_compare_command(CLI::App& app, CommandRegistry& registry);
void add_runs_command(CLI::App& app, CommandRegistry& registry);
// run, report and export.
void add_run_commands(CLI::App& app, CommandRegistry& registry);

}  // namespace hh::cli
