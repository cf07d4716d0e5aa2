// SPDX-License-Identifier: MIT
#include "sensors/sim/faults.hpp"

#include <array>
#include <utility>

namespace hh::sensors::sim {
namespace {
constexpr std::array<std::pair<ChipFault, std::string_view>, 8> names{
    {{ChipFault::none, "none"},
     {ChipFault::nack, "nack"},
     {ChipFault::bus_stuck, "bus_stuck"},
     {ChipFault::drdy_never, "drdy_never"},
     {ChipFault::frozen, "frozen"},
     {ChipFault::saturation, "saturation"},
     {ChipFault::bist_fail, "bist_fail"},
     {ChipFault::temperature_stuck, "temperature_stuck"}}};
}  // namespace

std::string_view fault_name(ChipFault fault) {
  for (const auto& [f, name] : names)
    if (f == fault) return name;
  return "?";
}

std::optional<ChipFault> parse_fault(std::string_view name) {
  for (const auto& [f, n] : names)
    if (n == name) return f;
  return std::nullopt;
}

}  // namespace hh::sensors::sim
