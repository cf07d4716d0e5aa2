// SPDX-License-Identifier: MIT
// [auxiliary.NAME] in the cage file (issue 25): a supply on the cage's buses for one of the satellite's own loads,
// read as an axis's supply is (profile, polarity and relays, limits) with every wrong key refused at file:line;
// `harness cage off` (force_off) ramps it down and switches it off like the coils; a simulation's client
// configuration never points it at the lab.
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "cage/force_off.hpp"
#include "cage/modbus_bus.hpp"
#include "cage/modbus_supply.hpp"
#include "cage/relay_board.hpp"
#include "common/errors.hpp"
#include "common/file_text.hpp"
#include "tests/cage/sim_fixture.hpp"

using namespace hh::cage;
using Catch::Matchers::Contains;
using hh::VirtualClock;

namespace {

const std::string kMtqX = R"(
[auxiliary.mtq_x]
connection = "tcp:127.0.0.1:1502?unit=4"
profile = "riden-rd6006"
polarity = "relay"
relay_board = "bridge"
relay_positive = [12, 13]
relay_negative = [14, 15]
load_resistance_ohm = 30.0
load_inductance_H = 0.002
max_current_A = 0.25
max_voltage_V = 12.0
)";

const std::string kHeater = R"(
[auxiliary.heater_1]
connection = "tcp:127.0.0.1:1502?unit=5"
profile = "riden-rd6006"
polarity = "none"
load_resistance_ohm = 50.0
max_current_A = 0.3
max_slew_A_per_s = 0.5
)";

std::string with_auxiliary(const std::string& tables) {
  return hh::read_text_file(test::example_path("sim.toml")) + tables;
}

// The example with the auxiliary tables, `from` replaced by `to` in them.
std::string edited(const std::string& from, const std::string& to, std::string tables = kMtqX + kHeater) {
  const auto at = tables.find(from);
  REQUIRE(at != std::string::npos);
  return with_auxiliary(tables.replace(at, from.size(), to));
}

std::string refusal(const std::string& text) {
  try {
    (void)test::config_from(text, "cage.toml");
  } catch (const hh::InputError& e) {
    return e.what();
  }
  FAIL("accepted");
  return {};
}

}  // namespace

TEST_CASE("[auxiliary.NAME] is read as an axis's supply is, with its own current limit",
          "[cage][config][auxiliary]") {
  const std::string text = with_auxiliary(kMtqX + kHeater);
  const CageConfig c = test::config_from(text, "cage.toml");
  REQUIRE(c.auxiliary.size() == 2);
  const AuxiliaryConfig& mtq = c.auxiliary_channel("mtq_x");
  CHECK(mtq.name == "mtq_x");
  CHECK(mtq.supply.endpoint.text() == "tcp:127.0.0.1:1502?unit=4");
  CHECK(mtq.supply.profile.name == "riden-rd6006");
  CHECK(mtq.supply.polarity == PolarityMethod::relay);
  CHECK(mtq.supply.relays->negative == std::array<int, 2>{14, 15});
  CHECK(mtq.supply.coil_resistance_ohm == 30.0);
  CHECK(mtq.supply.decay_wait_s() == Approx(5 * 0.002 / 30.0));
  CHECK(mtq.supply.max_current_A == 0.25);
  CHECK(mtq.supply.max_voltage_V == 12.0);
  CHECK(mtq.max_slew_A_per_s == c.limits.max_slew_A_per_s);  // [limits]' when not its own
  const AuxiliaryConfig& heater = c.auxiliary[1];
  CHECK(heater.name == "heater_1");
  CHECK(heater.max_slew_A_per_s == 0.5);
  CHECK(heater.supply.max_voltage_V == c.limits.max_voltage_V);
  CHECK_THAT(heater.where, Contains("cage.toml:"));
  CHECK_THROWS_WITH(c.auxiliary_channel("mtq_y"), Contains("no auxiliary channel 'mtq_y'"));
  // Without the tables there are none: existing cage files are unchanged.
  CHECK(test::example_config().auxiliary.empty());
}

TEST_CASE("a wrong [auxiliary.NAME] key is refused with file:line and the key", "[cage][config][auxiliary]") {
  CHECK_THAT(refusal(edited("max_current_A = 0.25\n", "")),
             Contains("cage.toml:") && Contains("key 'auxiliary.mtq_x.max_current_A': is required but missing"));
  CHECK_THAT(refusal(edited("max_current_A = 0.25", "max_current_A = 7")),
             Contains("max_current_A = 7 A for auxiliary channel mtq_x exceeds the riden-rd6006 rating of 6 A"));
  CHECK_THAT(refusal(edited("max_voltage_V = 12.0", "max_voltage_V = 61")),
             Contains("max_voltage_V = 61 V for auxiliary channel mtq_x exceeds the riden-rd6006 rating"));
  CHECK_THAT(refusal(edited("load_resistance_ohm = 30.0", "coil_resistance_ohm = 30.0")),
             Contains("key 'auxiliary.mtq_x.load_resistance_ohm': is required but missing"));
  CHECK_THAT(refusal(edited("load_inductance_H = 0.002", "load_inductance_H = 0.002\ncolour = \"red\"")),
             Contains("unknown key 'auxiliary.mtq_x.colour'"));
  CHECK_THAT(refusal(edited("?unit=4", "?unit=1")),
             Contains("key 'auxiliary.mtq_x.connection': 'tcp:127.0.0.1:1502?unit=1' is already used"));
  CHECK_THAT(refusal(edited("?unit=5", "?unit=4")),
             Contains("key 'auxiliary.heater_1.connection': 'tcp:127.0.0.1:1502?unit=4' is already used"));
  CHECK_THAT(refusal(edited("relay_positive = [12, 13]", "relay_positive = [0, 13]")),
             Contains("key 'auxiliary.mtq_x.relay_positive': relay 0 is already used by another axis"));
  CHECK_THAT(refusal(edited("relay_negative = [14, 15]", "relay_negative = [14, 16]")),
             Contains("relay 16 is not on board 'bridge'"));
  CHECK_THAT(refusal(edited("relay_board = \"bridge\"", "relay_board = \"bridj\"")),
             Contains("key 'auxiliary.mtq_x.relay_board': no [relay_boards.bridj] table"));
  CHECK_THAT(refusal(edited("polarity = \"none\"", "polarity = \"bipolar\"")),
             Contains("key 'auxiliary.heater_1.polarity': 'bipolar' needs a supply that drives signed current"));
  CHECK_THAT(refusal(edited("polarity = \"none\"", "polarity = \"none\"\nrelay_board = \"bridge\"")),
             Contains("key 'auxiliary.heater_1.relay_board': only for polarity = \"relay\""));
  CHECK_THAT(
      refusal(edited("max_slew_A_per_s = 0.5", "max_slew_A_per_s = 5")),
      Contains("key 'auxiliary.heater_1.max_slew_A_per_s': must be at most [limits]' max_slew_A_per_s (4 A/s)"));
  // An RD6006 moves in 1 mA steps: 0.005 A/s over its 0.12 s ramp interval moves 0.6 mA, less than one.
  CHECK_THAT(refusal(edited("max_slew_A_per_s = 0.5", "max_slew_A_per_s = 0.005")),
             Contains("max_slew_A_per_s = 0.005 A/s for auxiliary channel heater_1") &&
                 Contains("less than one current step"));
  CHECK_THAT(refusal(edited("[auxiliary.heater_1]", "[auxiliary.heater-1]")),
             Contains("auxiliary channel 'heater-1': a channel name is a letter, then letters, digits or '_'"));
  CHECK_THAT(refusal(edited("[auxiliary.heater_1]", "[auxiliary.h2345678901234567890123456789012x]")),
             Contains("at most 32 characters"));
  std::string many;
  for (int k = 0; k < 17; ++k)
    many += fmt::format(
        "\n[auxiliary.c{0}]\nconnection = \"tcp:127.0.0.1:1502?unit={1}\"\nprofile = \"riden-rd6006\"\n"
        "polarity = \"none\"\nload_resistance_ohm = 10\nmax_current_A = 0.1\n",
        k, 30 + k);
  CHECK_THAT(refusal(with_auxiliary(many)), Contains("17 channels, at most 16"));
}

TEST_CASE("a simulation's client configuration points the auxiliary channels at the simulator, never the lab",
          "[cage][config][auxiliary]") {
  VirtualClock clock;
  CageConfig config = test::config_from(with_auxiliary(kMtqX + kHeater), "cage.toml");
  config.auxiliary[0].supply.endpoint = parse_endpoint("tcp:192.0.2.7:502?unit=4");  // a lab gateway
  sim::SimulatedCage sim(config, test::exact_parameters(), clock);
  const CageConfig client = sim.client_config(config);
  for (std::size_t k = 0; k < 2; ++k) {
    CHECK(client.auxiliary[k].supply.endpoint.host == "127.0.0.1");
    CHECK(client.auxiliary[k].supply.endpoint.port == std::to_string(sim.tcp_port()));
    CHECK(client.auxiliary[k].supply.endpoint.unit == sim::unit_first_auxiliary + static_cast<int>(k));
  }
}

TEST_CASE("cage off ramps an auxiliary supply down within its own slew limit and switches it off",
          "[cage][force-off][auxiliary]") {
  VirtualClock clock;
  const CageConfig config = test::config_from(with_auxiliary(kHeater), "cage.toml");
  // The simulator serves the channel's RD6006 on its unit 20, with the coils' supply model.
  sim::SimulatedCage sim(config, test::exact_parameters(), clock);
  const CageConfig client = sim.client_config(config);

  {  // left on at 0.2 A, as a crashed campaign would leave it
    ModbusBusPool pool(client.bus, clock);
    ModbusSupply supply(client.auxiliary[0].supply, pool.bus(client.auxiliary[0].supply.endpoint), clock);
    supply.set_point(12.0, 0.2);
    supply.set_output(true);
    clock.advance_s(0.5);
  }
  REQUIRE(sim.auxiliary_state(0).output);
  REQUIRE(sim.auxiliary_current_A(0, clock.now_s()) == Approx(0.2).margin(1e-3));
  const double t0 = clock.now_s();
  const auto items = force_off(client, clock);
  REQUIRE(items.size() == 5);  // three supplies, the auxiliary channel, the relay board
  INFO(items[3].detail);
  CHECK(items[3].device == "auxiliary heater_1");
  CHECK(items[3].ok);
  CHECK_THAT(items[3].detail, Contains("was on at") && Contains("ramped down, output off"));
  CHECK_FALSE(sim.auxiliary_state(0).output);
  CHECK(sim.auxiliary_current_A(0, clock.now_s()) == 0);
  // Its own 0.5 A/s, not [limits]' 4 A/s: 0.2 A takes 0.4 s at least.
  double last_t = t0, last_i = 0.2, worst = 0;
  int steps = 0;
  for (const auto& e : sim.events()) {
    if (e.axis != sim::first_auxiliary_supply || e.what != "set_point" || e.time_s < t0) continue;
    const double di = std::abs(e.current_set_A - last_i);
    if (di > 0) worst = std::max(worst, e.time_s > last_t ? di / (e.time_s - last_t) : INFINITY);
    last_t = e.time_s;
    last_i = e.current_set_A;
    ++steps;
  }
  CHECK(steps >= 3);
  CHECK(worst <= 0.5 * 1.001);
  CHECK(last_i == 0);
  CHECK(clock.now_s() - t0 >= 0.2 / 0.5 * 0.95);
  CHECK(test::all_off(sim));

  // A channel whose supply does not answer: its item says so, and the coils are off all the same.
  CageConfig unserved = client;
  unserved.auxiliary[0].supply.endpoint = unserved.auxiliary[0].supply.endpoint.with_unit(99);
  const auto lost = force_off(unserved, clock);
  REQUIRE(lost.size() == 5);
  CHECK_FALSE(lost[3].ok);
  CHECK(lost[0].ok);
  CHECK(lost[4].ok);
  CHECK(test::all_off(sim));
}

TEST_CASE("the simulator's auxiliary supply on relays drives its load both ways and tells the listener",
          "[cage][sim][auxiliary]") {
  VirtualClock clock;
  const CageConfig config = test::config_from(with_auxiliary(kMtqX), "cage.toml");
  sim::SimulatedCage sim(config, test::exact_parameters(), clock);
  std::vector<std::pair<int, double>> told;
  sim.set_auxiliary_listener([&](int k, double current_A) { told.emplace_back(k, current_A); });
  const CageConfig client = sim.client_config(config);
  CHECK(client.auxiliary[0].supply.endpoint.unit == sim::unit_first_auxiliary);
  ModbusBusPool pool(client.bus, clock);
  ModbusSupply supply(client.auxiliary[0].supply, pool.bus(client.auxiliary[0].supply.endpoint), clock);
  const auto& relays = *client.auxiliary[0].supply.relays;
  ModbusRelayBoard board(client.relay_boards[0], pool.bus(client.relay_boards[0].endpoint));
  PolarityRelays polarity(board, relays, "mtq_x");
  for (const double level : {0.2, -0.1}) {
    polarity.close_pair(level >= 0 ? 1 : -1);
    supply.set_point(12.0, std::abs(level));
    supply.set_output(true);
    clock.advance_s(0.2);
    CHECK(sim.auxiliary_current_A(0, clock.now_s()) == Approx(level).margin(2e-3));
    REQUIRE_FALSE(told.empty());
    CHECK(told.back().first == 0);
    CHECK(told.back().second == Approx(level).margin(2e-3));
    CHECK(supply.read().current_out_A == Approx(std::abs(level)).margin(3e-3));  // its read-back, over Modbus
    supply.set_output(false);
    clock.advance_s(0.1);
    CHECK(told.back().second == 0);
    polarity.open_all();
  }
  CHECK(sim.stats().physics.hot_switches == 0);
  // The coils saw none of it: the cage's field is the ambient alone.
  CHECK((sim.true_field_uT(clock.now_s()) - sim.truth().ambient_uT(clock.now_s())).norm() < 1e-9);
}
