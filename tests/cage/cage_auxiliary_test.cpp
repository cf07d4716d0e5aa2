// SPDX-License-Identifier: MIT
// The Cage drives the cage file's auxiliary channels (issue 25) with the coils' safety: a supply channel ramped
// within its own slew limit, its polarity switched at zero current, its read-back checked; a command channel by
// its command; every way out — de_energise, the destructor, a stop signal (SIGINT, SIGTERM, SIGHUP), a failed command
// — leaves every channel off (supplies off with their relays open, safe_command run).
#include <cmath>
#include <csignal>
#include <filesystem>
#include <string>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "cage/cage.hpp"
#include "common/errors.hpp"
#include "common/file_text.hpp"
#include "common/stop_signal.hpp"
#include "tests/cage/scratch_log.hpp"
#include "tests/cage/sim_fixture.hpp"

using namespace hh::cage;
using Catch::Matchers::Contains;
using hh::VirtualClock;

namespace {

std::string example_text() { return hh::read_text_file(test::example_path("disturbance.toml")); }

// The example cage with its auxiliary channels, served by the simulator in virtual time, and the Cage that
// drives it.
struct AuxiliaryRig {
  VirtualClock clock;
  const CageConfig config = test::config_from(example_text(), "disturbance.toml");
  sim::SimulatedCage sim{config, test::exact_parameters(), clock};
  Cage cage{sim.client_config(config), clock};
};

// Every auxiliary supply of the simulator off: output off, no current, its relays open.
bool auxiliaries_off(const sim::SimulatedCage& sim, int count, double now_s) {
  for (int k = 0; k < count; ++k) {
    if (sim.auxiliary_state(k).output || std::abs(sim.auxiliary_current_A(k, now_s)) > 1e-6) return false;
    if (sim.circuit(sim::first_auxiliary_supply + k) != sim::Circuit::open) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("the cage drives an auxiliary supply both ways within its slew limit, through zero at a polarity switch",
          "[cage][sim][auxiliary]") {
  VirtualClock clock;
  const CageConfig config = test::config_from(example_text(), "disturbance.toml");
  sim::SimulatedCage sim(config, test::exact_parameters(), clock);
  {
    Cage cage(sim.client_config(config), clock);
    const AuxiliaryOutcome plus = cage.set_auxiliary("mtq_y", 0.08);
    CHECK(plus.channel == "mtq_y");
    CHECK(plus.level_set_A == Approx(0.08));
    REQUIRE(plus.readback_A);
    CHECK(*plus.readback_A == Approx(0.08).margin(0.004));
    CHECK(sim.auxiliary_current_A(1, clock.now_s()) == Approx(0.08).margin(1e-3));
    CHECK(sim.auxiliary_state(0).output == false);  // the others untouched
    const AuxiliaryOutcome minus = cage.set_auxiliary("mtq_y", -0.05);
    CHECK(*minus.readback_A == Approx(-0.05).margin(0.004));
    CHECK(sim.auxiliary_current_A(1, clock.now_s()) == Approx(-0.05).margin(1e-3));
    CHECK(sim.stats().physics.hot_switches == 0);
    CHECK(sim.stats().physics.both_pairs_closed == 0);
    // The slew limit of [limits] (4 A/s) on every step of the channel's set point.
    double last_t = -1, last_i = 0, worst = 0;
    for (const auto& e : sim.events()) {
      if (e.axis != sim::first_auxiliary_supply + 1 || e.what != "set_point") continue;
      if (last_t >= 0 && e.time_s > last_t)
        worst = std::max(worst, std::abs(e.current_set_A - last_i) / (e.time_s - last_t));
      last_t = e.time_s;
      last_i = e.current_set_A;
    }
    CHECK(worst <= 4.0 * 1.001);
    // Off: ramped down and the output switched off; a level beyond the rating is refused with nothing written.
    const AuxiliaryOutcome off = cage.set_auxiliary("mtq_y", 0);
    CHECK(off.level_set_A == 0);
    CHECK_FALSE(sim.auxiliary_state(1).output);
    CHECK_THROWS_WITH(
        cage.set_auxiliary("mtq_x", 0.2),
        Contains("auxiliary channel mtq_x: 0.2 A is beyond its max_current_A = 0.1 A (disturbance.toml:"));
    CHECK_THROWS_WITH(cage.set_auxiliary("mtq_q", 0.01), Contains("no auxiliary channel 'mtq_q'"));
    CHECK_FALSE(sim.auxiliary_state(0).output);
    // A coil set point and a channel at once; de_energise switches both off.
    cage.apply_field(Eigen::Vector3d(10, 20, -30));
    cage.set_auxiliary("mtq_z", -0.1);
    cage.set_auxiliary("mtq_x", 0.1);
    cage.de_energise();
    CHECK(test::all_off(sim));
    CHECK(auxiliaries_off(sim, 3, clock.now_s()));
    CHECK_FALSE(cage.may_be_energised());
    // The destructor too.
    cage.set_auxiliary("mtq_x", -0.1);
  }
  CHECK(auxiliaries_off(sim, 3, clock.now_s()));
  CHECK(sim.stats().physics.hot_switches == 0);
}

TEST_CASE("a stop signal while an auxiliary channel is on: every channel and coil off before StopRequested",
          "[cage][sim][auxiliary][signal]") {
  const int sig = GENERATE(SIGINT, SIGTERM, SIGHUP);
  CAPTURE(sig);
  hh::stop_signal::reset();
  AuxiliaryRig rig;
  auto& [clock, config, sim, cage] = rig;
  cage.apply_field(Eigen::Vector3d(0, 30, 0));
  cage.set_auxiliary("mtq_x", 0.1);
  cage.set_auxiliary("mtq_z", -0.07);
  CHECK(test::hold_until_signal(cage, sig) == sig);
  CHECK(test::all_off(sim));
  CHECK(auxiliaries_off(sim, 3, clock.now_s()));
  // Requested before a channel's level: nothing is energised.
  CHECK_THROWS_AS(cage.set_auxiliary("mtq_y", 0.05), hh::StopRequested);
  CHECK(auxiliaries_off(sim, 3, clock.now_s()));
  hh::stop_signal::reset();
}

TEST_CASE("an auxiliary supply that trips while the cage holds: the hold fails naming it, every channel and coil off",
          "[cage][sim][auxiliary][trip]") {
  AuxiliaryRig rig;
  auto& [clock, config, sim, cage] = rig;
  cage.apply_field(Eigen::Vector3d(0, 30, 0));
  cage.set_auxiliary("mtq_x", 0.1);
  cage.set_auxiliary("mtq_y", -0.05);
  cage.hold(3);  // held without a fault: nothing said
  sim::FaultSpec trip;
  trip.kind = sim::FaultKind::trip;
  trip.target = "auxiliary.mtq_y";
  trip.protection = "ovp";
  sim.add_fault(trip);
  CHECK_THROWS_WITH(cage.hold(5), Contains("supply mtq_y tripped: OVP"));
  CHECK(test::all_off(sim));
  CHECK(auxiliaries_off(sim, 3, clock.now_s()));
  CHECK_FALSE(cage.may_be_energised());
}

TEST_CASE("a command channel's failure runs the whole safe stop, and every way out its safe_command",
          "[cage][sim][auxiliary][command]") {
  VirtualClock clock;
  test::ScratchLog s;
  const CageConfig served = test::config_from(example_text(), "disturbance.toml");
  sim::SimulatedCage sim(served, test::exact_parameters(), clock);
  CageConfig client = sim.client_config(served);
  client.auxiliary.push_back(test::config_from(example_text() + fmt::format(R"(
[auxiliary.heater]
command = "echo set {{level}} >> {0}; test {{level}} != 0.300000"
safe_command = "echo safe >> {0}"
timeout_s = 2
max_current_A = 0.5
)",
                                                                            s.log()),
                                               "disturbance.toml")
                                 .auxiliary_channel("heater"));
  {
    Cage cage(client, clock);
    CHECK(s.logged() == "safe\n");  // the start-up takes it to a known state
    const AuxiliaryOutcome on = cage.set_auxiliary("heater", 0.2);
    CHECK_FALSE(on.readback_A.has_value());
    cage.set_auxiliary("mtq_x", 0.1);
    CHECK(cage.may_be_energised());
    // The command fails (its test exits 1 at 0.3 A): safe_command by the channel, then the safe stop's.
    CHECK_THROWS_AS(cage.set_auxiliary("heater", 0.3), hh::HardwareError);
    CHECK(auxiliaries_off(sim, 3, clock.now_s()));
    CHECK(test::all_off(sim));
    CHECK(s.logged() == "safe\nset 0.200000\nset 0.300000\nsafe\nsafe\n");
    CHECK_FALSE(cage.may_be_energised());
    cage.set_auxiliary("heater", 0.1);
  }
  // The destructor ran its safe_command.
  CHECK(s.logged() == "safe\nset 0.200000\nset 0.300000\nsafe\nsafe\nset 0.100000\nsafe\n");
}

TEST_CASE("a coil supply lost during a hold: the auxiliary channels are switched off all the same",
          "[cage][sim][auxiliary][fault]") {
  AuxiliaryRig rig;
  auto& [clock, config, sim, cage] = rig;
  cage.apply_field(Eigen::Vector3d(20, 0, 10));
  cage.set_auxiliary("mtq_x", 0.1);
  cage.set_auxiliary("mtq_y", -0.1);
  sim::FaultSpec silent;
  silent.kind = sim::FaultKind::no_reply;
  silent.target = "y";
  silent.count = 0;  // from now on
  sim.add_fault(silent);
  CHECK_THROWS_WITH(cage.hold(10, 0.5), Contains("axis y"));
  CHECK(auxiliaries_off(sim, 3, clock.now_s()));
  for (const int axis : {0, 2}) CHECK_FALSE(sim.supply_state(axis).output);
  CHECK(sim.circuit(1) == sim::Circuit::open);  // the lost supply's coil broken at its relays
}

TEST_CASE("an auxiliary supply lost with the coils and another channel on: they are off, it is named",
          "[cage][sim][auxiliary][fault]") {
  AuxiliaryRig rig;
  auto& [clock, config, sim, cage] = rig;
  cage.apply_field(Eigen::Vector3d(0, 0, 40));
  cage.set_auxiliary("mtq_x", 0.1);
  cage.set_auxiliary("mtq_y", -0.1);
  sim::FaultSpec silent;
  silent.kind = sim::FaultKind::no_reply;
  silent.target = "auxiliary.mtq_y";
  silent.count = 0;
  sim.add_fault(silent);
  CHECK_THROWS_WITH(cage.de_energise(), Contains("auxiliary channel mtq_y:") && Contains("its relays are open"));
  CHECK(test::all_off(sim));
  CHECK_FALSE(sim.auxiliary_state(0).output);
  CHECK(sim.circuit(sim::first_auxiliary_supply) == sim::Circuit::open);
  CHECK(sim.circuit(sim::first_auxiliary_supply + 1) == sim::Circuit::open);  // broken at its relays
  CHECK(sim.auxiliary_current_A(1, clock.now_s()) == 0);
  // A fault for a channel the cage file does not have is refused.
  silent.target = "auxiliary.mtq_q";
  CHECK_THROWS_WITH(sim.add_fault(silent), Contains("fault target 'auxiliary.mtq_q': the cage file has no"));
}

TEST_CASE("a fault's target: an axis, the relay board or an auxiliary channel", "[cage][sim][fault][auxiliary]") {
  const auto parsed = [](const std::string& target) {
    return sim::parse_fault(
        hh::TomlDocument::parse("kind = \"no_reply\"\ntarget = \"" + target + "\"\n", "faults.toml").root());
  };
  CHECK(parsed("auxiliary.mtq_x").target == "auxiliary.mtq_x");
  CHECK(parsed("relay").target == "relay");
  CHECK_THROWS_WITH(parsed("w"),
                    Contains("faults.toml:2: key 'target': 'w': one of x, y, z, relay or auxiliary.NAME"));
  CHECK_THROWS_WITH(parsed("auxiliary."), Contains("one of x, y, z, relay or auxiliary.NAME"));
}
