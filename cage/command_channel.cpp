// SPDX-License-Identifier: MIT
#include "cage/command_channel.hpp"

#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "common/echo.hpp"
#include "common/errors.hpp"

namespace hh::cage {

namespace {

std::string_view trimmed(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

}  // namespace

std::string command_for_level(const std::string& command, double level_A) {
  const std::string level = fmt::format("{:.6f}", level_A == 0 ? 0.0 : level_A);  // never "-0.000000"
  std::string out = command;
  for (auto at = out.find("{level}"); at != std::string::npos; at = out.find("{level}", at + level.size()))
    out.replace(at, 7, level);
  return out;
}

std::optional<double> printed_current_A(const std::string& output) {
  std::optional<double> found;
  std::istringstream lines(output);
  std::string line;
  while (std::getline(lines, line)) {
    const std::string_view text = trimmed(line);
    constexpr std::string_view key = "current_A";
    if (text.substr(0, key.size()) != key) continue;
    std::string_view rest = trimmed(text.substr(key.size()));
    if (rest.empty() || (rest.front() != '=' && rest.front() != ':')) continue;  // "current_Amps ...": not ours
    rest = trimmed(rest.substr(1));
    double value = 0;
    const auto [end, ec] = std::from_chars(rest.data(), rest.data() + rest.size(), value);
    if (rest.empty() || ec != std::errc() || end != rest.data() + rest.size() || !std::isfinite(value))
      throw std::invalid_argument(fmt::format("it printed {}, not a current in A", echo(text)));
    found = value;
  }
  return found;
}

CommandChannel::CommandChannel(std::string name, CommandChannelConfig config)
    : name_(std::move(name)), config_(std::move(config)) {}

ShellResult CommandChannel::make_safe() { return run_shell_command(config_.safe_command, config_.timeout_s); }

std::optional<double> CommandChannel::set_level(double level_A) {
  if (!std::isfinite(level_A) || std::abs(level_A) > config_.max_current_A)
    throw std::invalid_argument(fmt::format("auxiliary channel {}: level {} A is outside ±{} A ({})", name_, level_A,
                                            config_.max_current_A, config_.where_max_current));
  const ShellResult r = run_shell_command(command_for_level(config_.command, level_A), config_.timeout_s);
  std::string failure;
  std::optional<double> current;
  if (!r.ok()) {
    failure = r.describe(config_.timeout_s);
  } else {
    try {
      current = printed_current_A(r.out);
    } catch (const std::invalid_argument& e) {
      failure = e.what();
    }
  }
  if (failure.empty()) return current;
  const ShellResult safe = make_safe();
  throw HardwareError(
      fmt::format("auxiliary channel {}: the command for {} A ({}) failed: {}; safe_command {}", name_, level_A,
                  config_.where_command, failure,
                  safe.ok() ? std::string("ran") : "failed too: " + safe.describe(config_.timeout_s)));
}

}  // namespace hh::cage
