// SPDX-License-Identifier: MIT
// cage::read_status (`harness cage status`) against the simulated cage: what every supply and relay board says,
// a supply left on read back as it is, a silent supply recorded while the others are still read, and a supply of
// another model refused as a configuration error before a device failure.
#include "cage/cage_status.hpp"

#include <catch2/catch.hpp>

#include "cage/modbus_bus.hpp"
#include "cage/modbus_supply.hpp"
#include "cage/relay_board.hpp"
#include "cage/sim/faults.hpp"
#include "common/errors.hpp"
#include "tests/cage/sim_fixture.hpp"

using namespace hh::cage;
using Catch::Matchers::Contains;
using hh::VirtualClock;

TEST_CASE("read_status reads every supply and relay board and changes nothing", "[cage][status]") {
  VirtualClock clock;
  CageConfig truth = test::example_config();
  truth.bus.response_timeout_s = 0.1;
  sim::SimulatedCage sim(truth, test::exact_parameters(), clock);
  const CageConfig client = sim.client_config(truth);
  {  // supply x left on at 0.8 A through its positive relay pair
    ModbusBusPool pool(client.bus, clock);
    const AxisConfig& x = client.axes[0];
    ModbusRelayBoard board(client.relay_boards[0], pool.bus(client.relay_boards[0].endpoint));
    PolarityRelays relays(board, *x.relays, x.name);
    relays.close_pair(+1);
    ModbusSupply supply(x, pool.bus(x.endpoint), clock);
    supply.set_point(12.0, 0.8);
    supply.set_output(true);
    clock.advance_s(0.5);
  }
  const auto writes_before = sim.events().size();

  SECTION("every device answers") {
    const CageStatus s = read_status(client, clock);
    REQUIRE(s.supplies.size() == client.axes.size());
    for (std::size_t i = 0; i < s.supplies.size(); ++i) {
      INFO(s.supplies[i].error);
      CHECK(s.supplies[i].axis == &client.axes[i]);
      CHECK(s.supplies[i].error_kind == StatusError::none);
      REQUIRE(s.supplies[i].identity);
      REQUIRE(s.supplies[i].readback);
    }
    CHECK(s.supplies[0].readback->output_on);
    CHECK(s.supplies[0].readback->current_set_A == Approx(0.8).margin(1e-3));
    CHECK_FALSE(s.supplies[1].readback->output_on);
    REQUIRE(s.relay_boards.size() == client.relay_boards.size());
    REQUIRE(s.relay_boards[0].closed_relays);
    CHECK_FALSE(s.relay_boards[0].closed_relays->empty());
    REQUIRE(s.relay_boards[0].polarity);
    bool x_positive = false;
    for (const auto& [axis, state] : *s.relay_boards[0].polarity)
      if (axis == client.axes[0].name) x_positive = state == PolarityState::positive;
    CHECK(x_positive);
    CHECK_NOTHROW(s.throw_first_error());
    CHECK(sim.supply_state(0).output);  // nothing switched
    CHECK(sim.events().size() == writes_before);
  }
  SECTION("a silent supply is recorded as a device failure; the others are still read") {
    sim::FaultSpec f;
    f.kind = sim::FaultKind::no_reply;
    f.target = "x";
    f.count = 0;
    f.after_requests = static_cast<int>(sim.stats().units[sim::unit_x].requests);
    sim.add_fault(f);
    const CageStatus s = read_status(client, clock);
    CHECK(s.supplies[0].error_kind == StatusError::hardware);
    CHECK_FALSE(s.supplies[0].error.empty());
    CHECK_FALSE(s.supplies[0].readback);
    CHECK(s.supplies[1].error_kind == StatusError::none);
    CHECK(s.supplies[1].readback);
    CHECK(s.relay_boards[0].error.empty());
    CHECK_THROWS_AS(s.throw_first_error(), hh::HardwareError);
  }
  SECTION("a supply of another model is a configuration error, reported before a device failure") {
    CageConfig wrong = client;
    wrong.axes[1].profile = *builtin_profile("riden-rd6012");  // cage/examples/sim.toml's supplies are RD6006s
    sim::FaultSpec f;
    f.kind = sim::FaultKind::no_reply;
    f.target = "x";
    f.count = 0;
    f.after_requests = static_cast<int>(sim.stats().units[sim::unit_x].requests);
    sim.add_fault(f);
    const CageStatus s = read_status(wrong, clock);
    CHECK(s.supplies[0].error_kind == StatusError::hardware);
    INFO(s.supplies[1].error);
    CHECK(s.supplies[1].error_kind == StatusError::input);
    CHECK_FALSE(s.supplies[1].identity);
    CHECK_THROWS_AS(s.throw_first_error(), hh::InputError);
  }
}
