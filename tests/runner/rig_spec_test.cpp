// SPDX-License-Identifier: MIT
// RigSpec from a scenario and from options, and the rigs built from it: with and without a cage, and the
// refusal of a sensor the simulation leaves off the bus.
#include "runner/rig_spec.hpp"

#include <catch2/catch.hpp>

#include "cage/sim/default_cage.hpp"
#include "common/errors.hpp"
#include "runner/rig.hpp"
#include "scenarios/scenario.hpp"

using namespace hh;
using Catch::Matchers::Contains;

namespace {
scenarios::Scenario scenario(const std::string& campaign_extra) {
  return scenarios::parse_scenario(R"([campaign]
name = "t"
)" + campaign_extra + R"(
[campaign.sensors.rm3100]
cycle_count = 100
[campaign.sensors.mmc5983]
bandwidth_Hz = 400
set_reset = false
[[step]]
kind = "null"
)",
                                   "/tmp/rig.toml");
}
}  // namespace

TEST_CASE("a rig spec from a scenario carries its bus and its sensors' settings", "[runner][rig]") {
  const auto cage = cage::sim::default_cage_config();
  const runner::RigSpec spec = runner::rig_spec_from_scenario(scenario(""), cage);
  CHECK(spec.cage.has_value());
  CHECK(spec.bus.kind == runner::BusSpec::Kind::mcp2221);
  CHECK_FALSE(spec.bus.bridge.has_value());  // no `bridge`: the only one attached, not one with serial ""
  REQUIRE(spec.sensors.size() == 2);
  const bool mmc_first = std::holds_alternative<sensors::Mmc5983Settings>(spec.sensors[0]);
  const auto& mmc = std::get<sensors::Mmc5983Settings>(spec.sensors[mmc_first ? 0 : 1]);
  CHECK(mmc.bandwidth_hz == 400);
  CHECK_FALSE(mmc.set_reset);
  const auto& rm = std::get<sensors::Rm3100Settings>(spec.sensors[mmc_first ? 1 : 0]);
  CHECK(rm.address == 0x20);
  CHECK(rm.cycle_count[2] == 100);
  CHECK(spec.requested_by == "/tmp/rig.toml: the scenario");

  const runner::RigSpec dev =
      runner::rig_spec_from_scenario(scenario("bus = \"i2c-dev:/dev/i2c-7\"\nbridge = \"SN1\""), cage);
  CHECK(dev.bus.kind == runner::BusSpec::Kind::i2c_dev);
  CHECK(dev.bus.i2c_dev == "/dev/i2c-7");
  CHECK(dev.bus.bridge == "SN1");
}

TEST_CASE("a bus spec from options checks the I2C speed", "[runner][rig]") {
  const auto bus = runner::bus_from_options("", "0001", 100);
  CHECK(bus.kind == runner::BusSpec::Kind::mcp2221);
  CHECK(bus.bridge == "0001");
  CHECK(bus.i2c_speed_hz == 100000);
  CHECK(runner::bus_from_options("/dev/i2c-1", "", 400).kind == runner::BusSpec::Kind::i2c_dev);
  CHECK_THROWS_WITH(runner::bus_from_options("", "", 250), Contains("--i2c-speed-khz 250: choose 100 or 400"));
}

TEST_CASE("a simulated rig without a cage reads its sensors in the configured field", "[runner][rig]") {
  runner::RigSpec spec;
  sensors::Rm3100Settings rm;
  rm.cycle_count = {50, 50, 50};
  spec.sensors.push_back(rm);
  spec.initialise_sensors = false;
  runner::SimOptions sim;
  sim.config.sensors.field.mode = sensors::sim::FieldConfig::Mode::fixed;
  sim.seed = std::nullopt;
  const auto rig = runner::Rig::simulated(spec, sim, {});
  CHECK_FALSE(rig->has_cage());
  CHECK_THROWS_AS(rig->cage(), std::logic_error);
  CHECK(rig->truth().empty());
  REQUIRE(rig->sensors().size() == 1);
  rig->initialise_sensors();
  auto& driver = *rig->sensors().at("rm3100");
  CHECK(std::get<sensors::Rm3100Settings>(driver.settings()).cycle_count[0] == 50);
  // The chip's reading is K·B + b of the fixed field (noise aside).
  const auto truth = rig->simulated_sensor_truth();
  REQUIRE(truth.size() == 2);
  const sensors::sim::ChipTruth& t = truth[0].sensor == sensors::SensorKind::rm3100 ? truth[0] : truth[1];
  const Eigen::Vector3d expected = t.K * sim.config.sensors.field.fixed_uT + t.b_uT;
  CHECK((driver.read().field_uT - expected).cwiseAbs().maxCoeff() < 0.5);
}

TEST_CASE("a sensor the simulation leaves off the bus: refused, or met as a silent address", "[runner][rig]") {
  runner::RigSpec spec;
  spec.cage = cage::sim::default_cage_config();
  spec.sensors.push_back(sensors::Mmc5983Settings{});
  spec.requested_by = "--reference mmc5983";
  runner::SimOptions sim;
  sim.config.sensors.mmc5983.reset();
  CHECK_THROWS_WITH(runner::Rig::simulated(spec, sim, {}),
                    Contains("--reference mmc5983 reads the mmc5983 but the simulation config leaves it off"));
  sim.refuse_absent_sensors = false;
  CHECK_THROWS_AS(runner::Rig::simulated(spec, sim, {}), HardwareError);  // the driver's NACK
  spec.initialise_sensors = false;
  const auto rig = runner::Rig::simulated(spec, sim, {});
  CHECK(rig->has_cage());
  CHECK(rig->sensors().count("mmc5983") == 1);
}
