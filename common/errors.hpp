// SPDX-License-Identifier: MIT
#pragma once
// Error kinds shared by every layer. The CLI maps each kind to one documented exit code (README, "Exit codes").
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace hh {

// Bad input: a file, line, key or value that is missing, unreadable or malformed (exit 2).
// The message names what is at fault, e.g. "cage.toml:12: key 'x.max_current_A': must be > 0".
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A device or bus failed, or behaved out of specification (exit 4). Raised after the safe stop has run.
struct HardwareError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The operator (SIGINT) or the system (SIGTERM) asked us to stop; the safe stop has run.
struct StopRequested : std::runtime_error {
  explicit StopRequested(int signal_number)
      : std::runtime_error("stopped by signal " + std::to_string(signal_number)), signal(signal_number) {}
  int signal;
};

// A word parsed from input (a vocabulary parse_*), or hh::InputError "<where>: unknown <what> '<text>'".
template <typename E>
E required(std::optional<E> value, std::string_view where, std::string_view what, std::string_view text) {
  if (!value)
    throw InputError(std::string(where) + ": unknown " + std::string(what) + " '" + std::string(text) + "'");
  return *value;
}

}  // namespace hh
