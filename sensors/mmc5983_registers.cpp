// SPDX-License-Identifier: MIT
#include "sensors/mmc5983_registers.hpp"

namespace hh::sensors::mmc5983 {
namespace {
constexpr std::array<int, 4> bandwidths_hz{100, 200, 400, 800};
constexpr std::array<double, 4> measurement_times_s{8e-3, 4e-3, 2e-3, 0.5e-3};
constexpr std::array<int, 8> cm_frequencies_hz{0, 1, 10, 20, 50, 100, 200, 1000};
}  // namespace

std::optional<std::uint8_t> bandwidth_bits(int hz) {
  for (std::size_t i = 0; i < bandwidths_hz.size(); ++i)
    if (bandwidths_hz[i] == hz) return static_cast<std::uint8_t>(i);
  return std::nullopt;
}
int bandwidth_hz(std::uint8_t bw_bits) { return bandwidths_hz[bw_bits & ctrl1_bw_mask]; }
double measurement_time_s(std::uint8_t bw_bits) { return measurement_times_s[bw_bits & ctrl1_bw_mask]; }

std::optional<std::uint8_t> cm_freq_bits(int hz) {
  for (std::size_t i = 1; i < cm_frequencies_hz.size(); ++i)
    if (cm_frequencies_hz[i] == hz) return static_cast<std::uint8_t>(i);
  return std::nullopt;
}
int cm_frequency_hz(std::uint8_t cm_freq) { return cm_frequencies_hz[cm_freq & ctrl2_cm_freq_mask]; }

}  // namespace hh::sensors::mmc5983
