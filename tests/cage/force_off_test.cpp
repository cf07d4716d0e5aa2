// SPDX-License-Identifier: MIT
// `harness cage off` (cage::force_off) against the simulated cage when the configuration names the wrong supply
// model or a supply will not answer its status read: the model register decides the scale, the ramp keeps to
// the slew limit in real amps, and the output-off goes out blind before the failure is reported.
#include "cage/force_off.hpp"

#include <cmath>
#include <regex>

#include <catch2/catch.hpp>

#include "cage/sim/faults.hpp"
#include "tests/cage/sim_fixture.hpp"

using namespace hh::cage;
using Catch::Matchers::Contains;
using hh::VirtualClock;

namespace {

CageConfig with_profile(CageConfig config, const std::string& profile) {
  for (auto& axis : config.axes) axis.profile = *builtin_profile(profile);
  return config;
}

// The largest |ΔI|/Δt between successive set-point writes the simulated supply x saw after t0 (its own amps).
double max_slew_seen(const sim::SimulatedCage& sim, double t0, double start_A) {
  double last_t = t0, last_i = start_A, worst = 0;
  for (const auto& e : sim.events()) {
    if (e.axis != 0 || e.what != "set_point" || e.time_s < t0) continue;
    const double dt = e.time_s - last_t;
    const double di = std::abs(e.current_set_A - last_i);
    if (di > 0) worst = std::max(worst, dt > 0 ? di / dt : INFINITY);
    last_t = e.time_s;
    last_i = e.current_set_A;
  }
  return worst;
}

}  // namespace

TEST_CASE("cage off reads the model register: an RD6006 configured as an RD6012 is ramped in its own amps",
          "[cage][force-off]") {
  VirtualClock clock;
  const CageConfig truth = test::example_config();  // RD6006s: 1000 counts per A
  sim::SimulatedCage sim(truth, test::exact_parameters(), clock);
  test::leave_x_on(sim.client_config(truth), clock, 0.463);
  const double t0 = clock.now_s();

  test::EventLog log;
  const CageConfig wrong = sim.client_config(with_profile(truth, "riden-rd6012"));  // 100 counts per A
  const auto items = force_off(wrong, clock, log.sink());
  REQUIRE(items.size() == 4);
  INFO(items[0].detail);
  CHECK(items[0].ok);
  CHECK_THAT(items[0].detail, Contains("RD6006") && Contains("0.463 A") && Contains("not the riden-rd6012"));
  CHECK_FALSE(Contains("4.630 A").match(items[0].detail));
  CHECK(log.count(EventKind::warning) >= 1);
  CHECK(log.mentions("supply x: the supply is a Riden RD6006"));
  // The ramp took as long as 0.463 A at 4 A/s needs, not ten times as long, and never exceeded the slew.
  const double slew = truth.limits.max_slew_A_per_s;
  CHECK(max_slew_seen(sim, t0, 0.463) <= slew * 1.001);
  CHECK(test::all_off(sim));
  // The other supplies agree with the file's family but not its model: each is warned about too.
  CHECK(log.mentions("supply y: the supply is a Riden RD6006"));
}

TEST_CASE("cage off with an RD6012 configured as an RD6006 does not drop its current past the slew limit",
          "[cage][force-off]") {
  VirtualClock clock;
  const CageConfig truth = with_profile(test::example_config(), "riden-rd6012");
  sim::SimulatedCage sim(truth, test::exact_parameters(), clock);
  test::leave_x_on(sim.client_config(truth), clock, 3.0);
  const double t0 = clock.now_s();
  const auto items = force_off(sim.client_config(test::example_config()), clock);
  INFO(items[0].detail);
  CHECK(items[0].ok);
  CHECK_THAT(items[0].detail, Contains("RD6012") && Contains("3.000 A"));
  const double slew = truth.limits.max_slew_A_per_s;
  CHECK(max_slew_seen(sim, t0, 3.0) <= slew * 1.001);
  CHECK(clock.now_s() - t0 >= 3.0 / slew * 0.95);  // the whole ramp, not one write
  CHECK(test::all_off(sim));
}

TEST_CASE("cage off sends the output-off blind when a supply's status read fails", "[cage][force-off]") {
  VirtualClock clock;
  CageConfig truth = test::example_config();
  truth.bus.response_timeout_s = 0.1;
  sim::SimulatedCage sim(truth, test::exact_parameters(), clock);
  test::leave_x_on(sim.client_config(truth), clock, 0.8);

  SECTION("reads refused, the write accepted: the supply ends off, and the item still says what failed") {
    sim::FaultSpec f;
    f.kind = sim::FaultKind::exception;
    f.target = std::string(1, 'x');  // not = "x": GCC 12 -Wrestrict false positive (bug 105329)
    f.code = 4;
    f.count = 2;  // the model register and the status block
    f.after_requests = static_cast<int>(sim.stats().units[sim::unit_x].requests);
    sim.add_fault(f);
    const auto items = force_off(sim.client_config(truth), clock);
    INFO(items[0].detail);
    CHECK_FALSE(items[0].ok);
    CHECK_THAT(items[0].detail,
               Contains("server device failure") && Contains("output-off sent blind and acknowledged"));
    CHECK_FALSE(sim.supply_state(0).output);
    CHECK(items[1].ok);
    CHECK(items[3].ok);  // relays opened
  }
  SECTION("a supply silent for good: the blind write is tried, the others are still switched off") {
    test::silence_supply_x(sim);
    const auto before = sim.stats().units[sim::unit_x].requests;
    const auto items = force_off(sim.client_config(truth), clock);
    INFO(items[0].detail);
    CHECK_FALSE(items[0].ok);
    CHECK_THAT(items[0].detail, Contains("not acknowledged either"));
    // The model read, the status read and the blind write, each with its retries.
    CHECK(sim.stats().units[sim::unit_x].requests - before >=
          3 * (1 + static_cast<std::uint64_t>(truth.bus.retries)));
    CHECK(items[1].ok);
    CHECK(items[2].ok);
    CHECK(items[3].ok);
    CHECK(sim.circuit(0) == sim::Circuit::open);
  }
}
