// SPDX-License-Identifier: MIT
#include "runner/temperature_sampling.hpp"

#include <variant>

#include "runner/rig.hpp"
#include "sensors/mmc5983_driver.hpp"

namespace hh::runner {

std::optional<double> read_board_temperature_C(Rig& rig) {
  const auto it = rig.sensors().find("mmc5983");
  if (it == rig.sensors().end()) return std::nullopt;
  auto* chip = dynamic_cast<sensors::Mmc5983Driver*>(it->second.get());
  if (!chip) return std::nullopt;
  const auto& settings = chip->settings();
  if (!std::holds_alternative<sensors::Mmc5983Settings>(settings) ||
      std::get<sensors::Mmc5983Settings>(settings).continuous_frequency_hz != 0)
    return std::nullopt;
  try {
    return chip->read_temperature_C();
  } catch (const sensors::TemperatureUnavailable&) {
    return std::nullopt;  // a stuck Meas_T_Done flag: the samples go unstamped, the run goes on
  }
}

void stamp_temperature(std::vector<store::SampleRecord>& samples, std::optional<double> temperature_C) {
  if (!temperature_C) return;
  for (auto& s : samples)
    if (s.sensor == SensorKind::mmc5983) s.temperature_C = temperature_C;
}

}  // namespace hh::runner
