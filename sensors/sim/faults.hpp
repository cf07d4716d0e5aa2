// SPDX-License-Identifier: MIT
#pragma once
// Faults the chip models inject on request, from a Clock time on, so every error path of the drivers and
// the CLI is exercised rather than imagined.
#include <optional>
#include <string_view>

namespace hh::sensors::sim {

enum class ChipFault {
  none,
  nack,        // the chip stops acknowledging its address (unplugged, unpowered)
  bus_stuck,   // the chip holds SDA low: the whole bus is unusable
  drdy_never,  // conversions never finish: DRDY / Meas_M_Done stays low
  frozen,      // the output registers stop changing although data-ready keeps coming
  saturation,  // a field of twice full scale is added on X (a magnet next to the sensor)
  bist_fail,   // RM3100 only: the built-in self-test reports every axis failed
  // MMC5983MA only: Meas_T_Done never sets (a fault some parts show; the magnetic channel still works)
  temperature_stuck,
};

[[nodiscard]] std::string_view fault_name(ChipFault fault);
[[nodiscard]] std::optional<ChipFault> parse_fault(std::string_view name);

struct FaultPlan {
  ChipFault fault = ChipFault::none;
  double from_s = 0.0;  // Clock time from which it is active
  [[nodiscard]] bool active(ChipFault which, double now_s) const { return fault == which && now_s >= from_s; }
};

}  // namespace hh::sensors::sim
