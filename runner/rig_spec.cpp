// SPDX-License-Identifier: MIT
#include "runner/rig_spec.hpp"

#include <fmt/format.h>

#include "common/errors.hpp"

namespace hh::runner {

sensors::SensorSettings sensor_settings(const scenarios::SensorPlan& plan) {
  if (plan.sensor == SensorKind::rm3100) {
    sensors::Rm3100Settings s;
    s.address = static_cast<std::uint8_t>(plan.address);
    const auto cc = static_cast<std::uint16_t>(plan.cycle_count);
    s.cycle_count = {cc, cc, cc};
    return s;
  }
  sensors::Mmc5983Settings s;
  s.address = static_cast<std::uint8_t>(plan.address);
  s.bandwidth_hz = plan.bandwidth_Hz;
  s.set_reset = plan.set_reset;
  return s;
}

RigSpec rig_spec_from_scenario(const scenarios::Scenario& scenario, const cage::CageConfig& cage) {
  RigSpec spec;
  spec.cage = cage;
  if (scenario.bus.starts_with("i2c-dev:")) {
    spec.bus.kind = BusSpec::Kind::i2c_dev;
    spec.bus.i2c_dev = scenario.bus.substr(8);
  }
  if (!scenario.bridge_serial.empty()) spec.bus.bridge = scenario.bridge_serial;
  for (const auto& plan : scenario.sensors) spec.sensors.push_back(sensor_settings(plan));
  spec.requested_by = scenario.file.string() + ": the scenario";
  return spec;
}

BusSpec bus_from_options(const std::string& i2c_dev, const std::string& bridge, int i2c_speed_khz) {
  if (i2c_speed_khz != 100 && i2c_speed_khz != 400)
    throw InputError(fmt::format("--i2c-speed-khz {}: choose 100 or 400", i2c_speed_khz));
  BusSpec bus;
  bus.i2c_speed_hz = i2c_speed_khz * 1000;
  if (!i2c_dev.empty()) {
    bus.kind = BusSpec::Kind::i2c_dev;
    bus.i2c_dev = i2c_dev;
  }
  if (!bridge.empty()) bus.bridge = bridge;
  return bus;
}

}  // namespace hh::runner
