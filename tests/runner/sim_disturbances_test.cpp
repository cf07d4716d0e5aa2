// SPDX-License-Identifier: MIT
// The simulated satellite's sources driven by the simulated cage's auxiliary supplies (issue 25): a current set
// over Modbus on the channel's supply (unit 20) moves each chip's reading by K times the source's field at the
// chip's own position; a source no [auxiliary] table drives is refused naming both files.
#include <map>
#include <string>

#include <catch2/catch.hpp>

#include "cage/cage_config.hpp"
#include "cage/modbus_bus.hpp"
#include "cage/modbus_supply.hpp"
#include "cage/relay_board.hpp"
#include "cage/sim/simulated_cage.hpp"
#include "common/errors.hpp"
#include "common/file_text.hpp"
#include "common/toml_config.hpp"
#include "runner/campaign_sim_config.hpp"
#include "runner/rig.hpp"
#include "sensors/mmc5983_driver.hpp"
#include "sensors/rm3100_driver.hpp"

using namespace hh;
using Catch::Matchers::Contains;

namespace {

const std::string kAuxiliary = R"(
[auxiliary.mtq_x]
connection = "tcp:127.0.0.1:1502?unit=4"
profile = "riden-rd6006"
polarity = "none"
load_resistance_ohm = 30.0
max_current_A = 0.25
max_voltage_V = 12.0
)";

const std::string kSources = R"(
[disturbance.mtq_x]
kind = "torquer_rod"
position_m = [0.06, 0.10, 0.0]
axis = [1, 0, 0]
turns = 500
core_area_m2 = 7.854e-5
effective_permeability = 50.93
)";

cage::CageConfig cage_with_auxiliary() {
  const std::string path = std::string(HARNESS_SOURCE_DIR) + "/cage/examples/sim.toml";
  return cage::parse_cage_config(TomlDocument::parse(read_text_file(path) + kAuxiliary, "cage.toml"));
}

runner::RigSpec spec_for(const cage::CageConfig& cage) {
  runner::RigSpec spec;
  spec.cage = cage;
  spec.sensors.push_back(sensors::Rm3100Settings{});
  spec.sensors.push_back(sensors::Mmc5983Settings{});
  return spec;
}

// The mean of n readings (the chips' noise averaged down).
Eigen::Vector3d mean_reading(sensors::Magnetometer& m, int n) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) sum += m.read().field_uT;
  return sum / n;
}

}  // namespace

TEST_CASE("an auxiliary supply's current drives the simulated torquer rod each chip sees at its position",
          "[runner][rig][auxiliary]") {
  const cage::CageConfig cage = cage_with_auxiliary();
  runner::SimOptions options;
  options.config = runner::parse_campaign_sim_config(kSources, "sim.toml");
  REQUIRE(options.config.disturbances.size() == 1);
  const auto rig = runner::Rig::simulated(spec_for(cage), options, {});
  const cage::CageConfig client = rig->simulated_cage()->client_config(cage);
  const auto truth = rig->simulated_sensor_truth();
  REQUIRE(truth.size() == 2);

  std::map<std::string, Eigen::Vector3d> off;
  for (const auto& [name, m] : rig->sensors()) off[name] = mean_reading(*m, 20);
  cage::ModbusBusPool pool(client.bus, rig->clock());
  cage::ModbusSupply supply(client.auxiliary[0].supply, pool.bus(client.auxiliary[0].supply.endpoint), rig->clock());
  supply.set_point(12.0, 0.2);
  supply.set_output(true);
  rig->clock().sleep_s(0.2);
  const double current_A = rig->simulated_cage()->auxiliary_current_A(0, rig->clock().now_s());
  CHECK(current_A == Approx(0.2).margin(0.01));  // the true current, with the drawn supply errors
  for (const auto& t : truth) {
    const std::string name(to_string(t.sensor));
    const Eigen::Vector3d expected =
        t.K * sensors::sim::source_field_per_A_uT(options.config.disturbances[0], t.position_m) * current_A;
    const Eigen::Vector3d seen = mean_reading(*rig->sensors().at(name), 20) - off[name];
    INFO(name << ": expected " << expected.transpose() << " µT, seen " << seen.transpose());
    CHECK(expected.norm() > 5);  // tens of µT at the MMC5983MA, several at the RM3100
    CHECK((seen - expected).norm() < 0.02 * expected.norm() + 0.3);
  }
  supply.set_output(false);
  rig->clock().sleep_s(0.2);
  for (const auto& [name, m] : rig->sensors()) CHECK((mean_reading(*m, 20) - off[name]).norm() < 0.3);
}

TEST_CASE("a simulated source no auxiliary channel drives is refused naming both files", "[runner][rig][auxiliary]") {
  runner::SimOptions options;
  std::string sources = kSources;
  sources.replace(sources.find("mtq_x"), 5, "mtq_q");
  options.config = runner::parse_campaign_sim_config(sources, "sim.toml");
  CHECK_THROWS_WITH(runner::Rig::simulated(spec_for(cage_with_auxiliary()), options, {}),
                    Contains("sim.toml: [disturbance.mtq_q]: no [auxiliary.mtq_q] of the cage file cage.toml"));
  runner::RigSpec no_cage;
  no_cage.sensors.push_back(sensors::Mmc5983Settings{});
  CHECK_THROWS_WITH(runner::Rig::simulated(no_cage, options, {}), Contains("[disturbance] needs a cage"));
}

TEST_CASE("the example cage with three torquer supplies and its simulated satellite drive every rod",
          "[runner][rig][auxiliary]") {
  const cage::CageConfig cage =
      cage::load_cage_config(std::string(HARNESS_SOURCE_DIR) + "/cage/examples/disturbance.toml");
  REQUIRE(cage.auxiliary.size() == 3);
  runner::SimOptions options;
  options.config =
      runner::load_campaign_sim_config(std::string(HARNESS_SOURCE_DIR) + "/scenarios/disturbance-sim.toml");
  REQUIRE(options.config.disturbances.size() == 3);
  const auto rig = runner::Rig::simulated(spec_for(cage), options, {});
  const cage::CageConfig client = rig->simulated_cage()->client_config(cage);
  cage::ModbusBusPool pool(client.bus, rig->clock());
  cage::ModbusRelayBoard board(client.relay_boards[0], pool.bus(client.relay_boards[0].endpoint));
  const auto truth = rig->simulated_sensor_truth();
  for (std::size_t k = 0; k < 3; ++k) {
    const cage::AuxiliaryConfig& x = client.auxiliary[k];
    std::map<std::string, Eigen::Vector3d> off;
    for (const auto& [name, m] : rig->sensors()) off[name] = mean_reading(*m, 10);
    cage::ModbusSupply supply(x.supply, pool.bus(x.supply.endpoint), rig->clock());
    cage::PolarityRelays relays(board, *x.supply.relays, x.name);
    relays.close_pair(-1);  // the negative pair: −0.1 A
    supply.set_point(6.0, 0.1);
    supply.set_output(true);
    rig->clock().sleep_s(0.1);
    const double current_A = rig->simulated_cage()->auxiliary_current_A(static_cast<int>(k), rig->clock().now_s());
    CHECK(current_A == Approx(-0.1).margin(0.005));
    for (const auto& t : truth) {
      const std::string name(to_string(t.sensor));
      // Saturation is 0.1 % short of linear at 0.2 A·m²: the small-signal field stands for it to 0.5 %.
      const Eigen::Vector3d expected =
          t.K * sensors::sim::source_field_per_A_uT(options.config.disturbances[k], t.position_m) * current_A;
      const Eigen::Vector3d seen = mean_reading(*rig->sensors().at(name), 10) - off[name];
      INFO(x.name << " at " << name << ": expected " << expected.transpose() << " µT, seen " << seen.transpose());
      CHECK(expected.norm() > (t.sensor == SensorKind::mmc5983 ? 10.0 : 2.0));
      CHECK((seen - expected).norm() < 0.01 * expected.norm() + 0.3);
    }
    supply.set_output(false);
    rig->clock().sleep_s(0.1);
    relays.open_all();
  }
  CHECK(rig->simulated_cage()->stats().physics.hot_switches == 0);
}
