// SPDX-License-Identifier: MIT
#pragma once
// The hardware of a rig as data: the cage (none for `harness sensors`, which reads magnetometers only), the
// bus the magnetometers sit on, and the magnetometers with their settings. Built from a scenario or from
// command-line options; Rig builds the real or the simulated hardware from it.
#include <optional>
#include <string>
#include <vector>

#include "cage/cage_config.hpp"
#include "scenarios/scenario.hpp"
#include "sensors/sample.hpp"

namespace hh::runner {

struct BusSpec {
  enum class Kind { mcp2221, i2c_dev };
  Kind kind = Kind::mcp2221;
  std::string i2c_dev;                // i2c_dev: the device node, e.g. /dev/i2c-1
  std::optional<std::string> bridge;  // mcp2221: USB serial number or HID path; none: the only one attached
  int i2c_speed_hz = 400000;          // mcp2221 (and its simulated twin): 100 or 400 kHz
};

struct RigSpec {
  std::optional<cage::CageConfig> cage;  // none: magnetometers only
  BusSpec bus;
  std::vector<sensors::SensorSettings> sensors;  // at most one of each kind
  // false: the drivers are built but the chips left as found, for a self-test or for the caller to check the
  // settings first and then call Rig::initialise_sensors().
  bool initialise_sensors = true;
  // Who asks for the sensors, named in refusals: "FILE: the scenario", "--reference rm3100".
  std::string requested_by;
};

// The scenario's bus (`bus`, `bridge`) and sensors with their settings, around the given cage.
[[nodiscard]] RigSpec rig_spec_from_scenario(const scenarios::Scenario& scenario, const cage::CageConfig& cage);

// The driver settings of one planned sensor (rm3100 or mmc5983).
[[nodiscard]] sensors::SensorSettings sensor_settings(const scenarios::SensorPlan& plan);

// "--i2c-dev PATH" when `i2c_dev` is not empty, else the MCP2221A `bridge` (empty: the only one) at
// `i2c_speed_khz` (100 or 400; hh::InputError otherwise).
[[nodiscard]] BusSpec bus_from_options(const std::string& i2c_dev, const std::string& bridge, int i2c_speed_khz);

}  // namespace hh::runner
