// SPDX-License-Identifier: MIT
#pragma once
// An auxiliary channel driven by an external command (`[auxiliary.NAME]` with `command`): the satellite's own
// ground-support equipment sets a magnetorquer's or heater's current through its vendor's tool. The level (A) is
// substituted for `{level}` (fixed-point, 6 decimals: "-0.125000"), the command runs under a deadline
// (common/shell_command.hpp), and when it prints a line `current_A = NUMBER` (or `current_A: NUMBER`) that is the
// channel's read-back. A command that fails — a non-zero exit, a signal, the deadline, a `current_A` line that
// is not a finite number — is followed by `safe_command` (which takes no level) before the error is raised: the
// load never stays at a level nobody confirmed.
#include <optional>
#include <string>

#include "common/shell_command.hpp"

namespace hh::cage {

struct CommandChannelConfig {
  std::string command;                                               // with {level}
  std::string safe_command;                                          // switches the load off; no {level}
  double timeout_s = 10;                                             // each run's deadline
  double max_current_A = 0;                                          // |level| at most this (the load's rating)
  std::string where_command, where_safe_command, where_max_current;  // "cage.toml:40"
};

// The command text for a level.
[[nodiscard]] std::string command_for_level(const std::string& command, double level_A);

// The read-back a command printed: the last `current_A = NUMBER` line, nullopt when there is none; throws
// std::invalid_argument naming the line when one says current_A but holds no finite number.
[[nodiscard]] std::optional<double> printed_current_A(const std::string& output);

class CommandChannel {
 public:
  CommandChannel(std::string name, CommandChannelConfig config);
  // Runs the command for `level_A`: the read-back it printed, if any. A level beyond ±max_current_A or not finite
  // is refused (std::invalid_argument) before anything runs; a failed command throws hh::HardwareError naming
  // the channel and how it failed, after safe_command ran (its outcome in the message).
  std::optional<double> set_level(double level_A);
  // Runs safe_command; never throws for the command's own failure (it is in the result).
  ShellResult make_safe();
  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] const CommandChannelConfig& config() const { return config_; }

 private:
  std::string name_;
  CommandChannelConfig config_;
};

}  // namespace hh::cage
