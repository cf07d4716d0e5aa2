// SPDX-License-Identifier: MIT
#include "sensors/rm3100_registers.hpp"

#include <array>
#include <cmath>
#include <utility>

namespace hh::sensors::rm3100 {
namespace {
constexpr std::array<std::pair<double, double>, 5> gain_table{
    {{50, 20}, {100, 38}, {200, 75}, {300, 113}, {400, 150}}};
}  // namespace

double gain_counts_per_uT(std::uint16_t cycle_count) {
  const double cc = cycle_count;
  std::size_t i = 1;
  while (i + 1 < gain_table.size() && cc > gain_table[i].first) ++i;
  const auto [c0, g0] = gain_table[i - 1];
  const auto [c1, g1] = gain_table[i];
  return g0 + (g1 - g0) * (cc - c0) / (c1 - c0);
}

double axis_conversion_time_s(std::uint16_t cycle_count) { return cycle_count / (200.0 * 440.0); }

double tmrc_period_s(std::uint8_t tmrc) { return std::ldexp(1.0 / 600.0, tmrc - tmrc_fastest); }

std::int32_t full_scale_counts(std::uint16_t cycle_count) {
  return static_cast<std::int32_t>(std::lround(full_scale_uT * gain_counts_per_uT(cycle_count)));
}

}  // namespace hh::sensors::rm3100
