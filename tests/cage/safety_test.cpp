// SPDX-License-Identifier: MIT
// Safety defects of the cage owner, each against the simulated cage: ramps that cannot move, a safe stop that
// trusts the decay time instead of the read-back, a frozen read-back during a hold, and two owners of one serial
// port. The shared ramp step itself is tested without hardware.
#include <cmath>
#include <fstream>
#include <iterator>
#include <regex>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "cage/modbus_bus.hpp"
#include "cage/ramp.hpp"
#include "cage/sim/faults.hpp"
#include "common/errors.hpp"
#include "tests/cage/sim_fixture.hpp"

using namespace hh::cage;
using Catch::Matchers::Contains;
using hh::VirtualClock;

namespace {

SupplyProfile coarse_profile() {
  SupplyProfile p = *builtin_profile("riden-rd6006");
  p.current_scale = 10;  // 0.1 A per register count: a coarse `generic` supply
  return p;
}

std::string sim_toml_with(const std::string& from, const std::string& to) {
  const std::string text = std::regex_replace(
      [] {
        std::ifstream in(test::example_path("sim.toml"));
        return std::string(std::istreambuf_iterator<char>(in), {});
      }(),
      std::regex(from), to);
  return text;
}

// The measured registers of `target` stop updating for good, after `requests` requests.
sim::FaultSpec frozen_from(std::uint64_t requests, const std::string& target) {
  sim::FaultSpec f;
  f.kind = sim::FaultKind::frozen_readback;
  f.target = target;
  f.count = 0;
  f.after_requests = static_cast<int>(requests);
  return f;
}

}  // namespace

TEST_CASE("a ramp step moves at least one register step and never past the goal", "[cage][ramp]") {
  const SupplyProfile p = coarse_profile();
  // slew × interval = 0.01 A: a tenth of the register step. The old rule rounded I − 0.01 back to I for ever.
  for (const auto& [from, goal] : std::vector<std::pair<double, double>>{{2.0, 0.0}, {0.0, 2.0}, {-1.3, 0.5}}) {
    double current = from;
    int steps = 0;
    while (current != goal) {
      const RampStep s = ramp_step(p, 0.1, 0.1, current, goal);
      INFO("from " << from << " to " << goal << ": step " << steps << " at " << current);
      REQUIRE(std::abs(s.next_A - current) >= 0.1 - 1e-12);               // progress
      REQUIRE((goal - s.next_A) * (goal - current) >= 0);                 // never past the goal
      CHECK(s.min_wait_s == Approx(std::abs(s.next_A - current) / 0.1));  // and never faster than the slew
      current = s.next_A;
      REQUIRE(++steps <= static_cast<int>(std::ceil(std::abs(goal - from) / 0.1)) + 1);
    }
  }
  // An ordinary slew: strides of slew × interval, quantised.
  const SupplyProfile fine = *builtin_profile("riden-rd6006");
  const RampStep s = ramp_step(fine, 4.0, 0.12, 0.0, 2.0);
  CHECK(s.next_A == Approx(0.48));
  CHECK(s.min_wait_s == Approx(0.12));
  CHECK(ramp_step(fine, 4.0, 0.12, 1.9, 2.0).next_A == 2.0);
  CHECK(ramp_step(fine, 4.0, 0.12, 2.0, 2.0).min_wait_s == 0);
}

TEST_CASE("the configuration refuses a slew that cannot move one supply step per ramp interval",
          "[cage][ramp][config]") {
  const std::string text = sim_toml_with("max_slew_A_per_s = 4.0", "max_slew_A_per_s = 0.002");
  const auto line =
      1 + std::count(text.begin(), text.begin() + static_cast<long>(text.find("max_slew_A_per_s")), '\n');
  try {
    (void)test::config_from(text, "slow.toml");
    FAIL("a slew of 0.002 A/s was accepted");
  } catch (const hh::InputError& e) {
    CHECK_THAT(e.what(), Contains(fmt::format("slow.toml:{}: key 'limits.max_slew_A_per_s'", line)) &&
                             Contains("riden-rd6006 (0.001 A)") && Contains("at least 0.008333 A/s"));
  }
  // 1e-300 A/s would wait 1e297 s per step (sleep_for overflowed and the ramp applied full current at once).
  CHECK_THROWS_AS(test::config_from(sim_toml_with("max_slew_A_per_s = 4.0", "max_slew_A_per_s = 1e-300")),
                  hh::InputError);
  CHECK_NOTHROW(test::config_from(sim_toml_with("max_slew_A_per_s = 4.0", "max_slew_A_per_s = 0.0084")));
}

TEST_CASE("a Cage built in code with a slew that cannot move is refused before it connects", "[cage][ramp]") {
  VirtualClock clock;
  const CageConfig config = test::example_config();
  sim::SimulatedCage sim(config, test::exact_parameters(), clock);
  CageConfig slow = sim.client_config(config);
  slow.limits.max_slew_A_per_s = 0.002;  // the Riden's 1 mA step needs 0.0083 A/s at a 0.12 s interval
  CHECK_THROWS_WITH(Cage(slow, clock), Contains("max_slew_A_per_s") && Contains("0.001 A"));
  auto stats = sim.stats();
  CHECK(stats.units[sim::unit_x].requests == 0);
}

TEST_CASE("the safe stop reads the coil current back before it opens the relays", "[cage][sim][safe-stop]") {
  VirtualClock clock;
  // The real coils have 0.5 H (τ ≈ 0.16 s); the configuration believes 0.1 mH, so its decay wait is 0.16 ms.
  CageConfig truth = test::example_config();
  for (auto& a : truth.axes) a.coil_inductance_H.reset();
  sim::SimParameters params = test::exact_parameters();
  params.coil_inductance_H = 0.5;
  sim::SimulatedCage sim(truth, params, clock);
  CageConfig believed = sim.client_config(test::example_config());
  for (auto& a : believed.axes) a.coil_inductance_H = 1e-4;
  test::EventLog log;
  {
    Cage cage(believed, clock, log.sink());
    cage.apply_field(Eigen::Vector3d(60, -60, 60));
    cage.de_energise();
  }
  CHECK(test::all_off(sim));
  CHECK(sim.stats().physics.hot_switches == 0);  // no relay opened under current
  CHECK(log.count(EventKind::fault) == 0);
}

TEST_CASE("a current read-back that stops moving during a hold is an event", "[cage][sim][hold]") {
  VirtualClock clock;
  const CageConfig config = test::example_config();
  sim::SimParameters params;  // the default simulation: read-back noise of half a count
  params.seed = 7;
  sim::SimulatedCage sim(config, params, clock);
  test::EventLog log;
  Cage cage(sim.client_config(config), clock, log.sink());
  cage.apply_field(Eigen::Vector3d(30, 30, 30));
  cage.hold(60);
  CHECK_FALSE(log.mentions("read-back frozen"));  // a live read-back moves
  sim.add_fault(frozen_from(sim.stats().units.at(2).requests, "y"));
  cage.hold(60);
  CHECK(log.mentions("supply y: read-back frozen?"));
  // The safe stop cannot see y's current decay through a frozen read-back: it opens the relays all the same
  // (the coil must not stay connected) and says so.
  CHECK_THROWS_WITH(cage.de_energise(), Contains("axis y: supply y still reads back"));
  CHECK(test::all_off(sim));
}

TEST_CASE("a serial port is driven by one process only", "[cage][sim][rtu][lock]") {
  VirtualClock clock;
  const CageConfig config = test::example_config();
  sim::ServeOptions serve;
  serve.tcp = false;
  serve.rtu = true;
  sim::SimulatedCage sim(config, test::exact_parameters(), clock, serve);
  const CageConfig client = sim.client_config(config, true);
  ModbusBus first(client.axes[0].endpoint, config.bus, clock);
  (void)first.read_registers(sim::unit_x, 3, 0, 1, "test");
  ModbusBus second(client.axes[0].endpoint, config.bus, clock);
  CHECK_THROWS_WITH(second.read_registers(sim::unit_x, 3, 0, 1, "test"),
                    Contains("the serial port is in use by another process"));
  CHECK_THROWS_AS(Cage(client, clock), hh::InputError);
}
