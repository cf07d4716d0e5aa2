// SPDX-License-Identifier: MIT
#include "doctor/doctor.hpp"

#include <algorithm>
#include <map>
#include <memory>
#include <optional>

#include <fmt/format.h>

#include "cage/sim/simulated_cage.hpp"
#include "common/errors.hpp"
#include "doctor/host_checks.hpp"
#include "doctor/rig_checks.hpp"
#include "runner/campaign_sim_config.hpp"
#include "runner/model_ambient.hpp"
#include "runner/rig_spec.hpp"
#include "runner/sim_disturbances.hpp"
#include "scenarios/scenario.hpp"
#include "sensors/hidapi_device.hpp"
#include "sensors/i2c_dev_bus.hpp"
#include "sensors/mcp2221_bridge.hpp"
#include "sensors/mmc5983_driver.hpp"
#include "sensors/rm3100_driver.hpp"
#include "sensors/sim/sim_bench.hpp"

namespace hh::doctor {

bool DoctorReport::any(Status s) const {
  return std::any_of(checks.begin(), checks.end(), [s](const Finding& c) { return c.status == s; });
}

namespace {

using Chips = std::map<std::string, std::unique_ptr<sensors::Magnetometer>>;

void add_chips(sensors::I2cBus& bus, Clock& clock, const std::vector<sensors::SensorSettings>& settings, Chips& out) {
  for (const auto& s : settings) {
    if (std::holds_alternative<sensors::Rm3100Settings>(s))
      out.emplace("rm3100",
                  std::make_unique<sensors::Rm3100Driver>(bus, clock, std::get<sensors::Rm3100Settings>(s)));
    else
      out.emplace("mmc5983",
                  std::make_unique<sensors::Mmc5983Driver>(bus, clock, std::get<sensors::Mmc5983Settings>(s)));
  }
}

// The chips each set up (initialised) and self-tested; returns the one to read fields with (the RM3100 when
// it passed, else the MMC5983MA), or null.
sensors::Magnetometer* test_chips(Chips& chips, std::vector<Finding>& out) {
  std::map<std::string, sensors::Magnetometer*> usable;
  for (auto& [name, chip] : chips) {
    try {
      chip->initialise();
      usable.emplace(name, chip.get());
    } catch (const std::exception& e) {
      out.push_back(
          fail(name, e.what(), "Check the sensor board's power, SDA/SCL wiring and pull-ups, and its I2C address."));
    }
  }
  const auto checks = sensor_checks(usable);
  out.insert(out.end(), checks.begin(), checks.end());
  for (const std::string name : {"rm3100", "mmc5983"}) {
    const auto it = usable.find(name);
    if (it == usable.end()) continue;
    const bool passed = std::any_of(checks.begin(), checks.end(),
                                    [&](const Finding& c) { return c.name == name && c.status != Status::fail; });
    if (passed) return it->second;
  }
  return nullptr;
}

void cage_part(const cage::CageConfig& client, Clock& clock, sensors::Magnetometer* field_sensor,
               std::vector<Finding>& out) {
  bool supplies_ok = false;
  const auto supplies = supply_checks(client, clock, supplies_ok);
  out.insert(out.end(), supplies.begin(), supplies.end());
  if (!supplies_ok) {
    out.push_back(warn("energised checks", "skipped: a supply failed above, so nothing was energised",
                       "Fix the supplies first, then run the doctor again."));
    return;
  }
  const auto energised = energised_checks(client, clock, field_sensor);
  out.insert(out.end(), energised.begin(), energised.end());
}

}  // namespace

DoctorReport run_doctor(const DoctorOptions& o) {
  if (o.scenario_file && !o.cage_file)
    throw InputError("--scenario needs --cage: the scenario's sensors are checked in the cage they run in");
  if (!o.sim && (o.sim_config || !o.faults.empty()))
    throw InputError("--sim-config and --fault are for the simulated cage: give --sim too");
  std::optional<cage::CageConfig> config;
  if (o.cage_file) config = runner::load_cage_with_ambient(*o.cage_file);
  std::vector<sensors::SensorSettings> settings{sensors::Rm3100Settings{}, sensors::Mmc5983Settings{}};
  runner::BusSpec bus;
  if (o.scenario_file) {
    const runner::RigSpec spec = runner::rig_spec_from_scenario(scenarios::load_scenario(*o.scenario_file), *config);
    settings = spec.sensors;
    bus = spec.bus;
  }

  DoctorReport report;
  auto& out = report.checks;
  if (o.sim) {
    const runner::CampaignSimConfig sim_config = runner::load_campaign_sim_config(o.sim_config);
    VirtualClock clock;
    out.push_back(pass("host", "simulated cage and sensor bench (--sim): USB, permission and port checks skipped"));
    std::optional<sensors::sim::DisturbanceBoard> disturbances;  // before sim_cage: its listener drives it
    std::unique_ptr<cage::sim::SimulatedCage> sim_cage;
    std::unique_ptr<sensors::sim::SimBench> bench;
    sensors::Mcp2221Options bridge;
    bridge.i2c_speed_hz = bus.i2c_speed_hz;
    try {
      if (config) {
        sim_cage = std::make_unique<cage::sim::SimulatedCage>(*config, sim_config.cage, clock,
                                                              cage::sim::ServeOptions{}, o.faults);
        const cage::sim::SimulatedCage* sim = sim_cage.get();
        sensors::sim::SimBench::FieldAtPosition field_at(
            [sim](const Eigen::Vector3d& p) { return sensors::sim::FieldSource(sim->field_at(p)); });
        // The satellite's own sources, driven by the auxiliary supplies (runner/sim_disturbances.hpp).
        disturbances = runner::couple_disturbances(*config, sim_config.disturbances, sim_config.file, *sim_cage);
        if (disturbances) field_at = disturbances->wrap(std::move(field_at));
        bench = std::make_unique<sensors::sim::SimBench>(sim_config.sensors, clock, field_at, bridge);
      } else {
        bench = std::make_unique<sensors::sim::SimBench>(
            sim_config.sensors, clock, sensors::sim::make_field_source(sim_config.sensors.field), bridge);
      }
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& e) {
      out.push_back(fail("sensor bus", e.what(), "Fix the simulation config named above."));
      return report;
    }
    Chips chips;
    add_chips(bench->bus(), clock, settings, chips);
    sensors::Magnetometer* field_sensor = test_chips(chips, out);
    if (config) cage_part(sim_cage->client_config(*config), clock, field_sensor, out);
    return report;
  }

  // The lab.
  const auto bridges = bridge_checks();
  out.insert(out.end(), bridges.begin(), bridges.end());
  const auto i2c = i2c_dev_checks();
  out.insert(out.end(), i2c.begin(), i2c.end());
  if (config) {
    const auto ports = serial_port_checks(*config);
    out.insert(out.end(), ports.begin(), ports.end());
  }
  SteadyClock clock;
  std::unique_ptr<sensors::I2cBus> i2c_bus;
  try {
    if (bus.kind == runner::BusSpec::Kind::i2c_dev) {
      i2c_bus = std::make_unique<sensors::I2cDevBus>(bus.i2c_dev);
    } else {
      sensors::Mcp2221Options bridge;
      bridge.i2c_speed_hz = bus.i2c_speed_hz;
      const auto info = sensors::choose_mcp2221_bridge(sensors::list_mcp2221_bridges(), bus.bridge);
      i2c_bus = std::make_unique<sensors::Mcp2221Bridge>(sensors::open_hidapi_device(info), clock, bridge);
    }
    out.push_back(pass("sensor bus", i2c_bus->description()));
  } catch (const std::exception& e) {
    out.push_back(fail("sensor bus", e.what(), "Fix the bridge checks above first (plugged in, hidraw access)."));
  }
  sensors::Magnetometer* field_sensor = nullptr;
  Chips chips;
  if (i2c_bus) {
    add_chips(*i2c_bus, clock, settings, chips);
    field_sensor = test_chips(chips, out);
  }
  if (config) cage_part(*config, clock, field_sensor, out);
  return report;
}

}  // namespace hh::doctor
