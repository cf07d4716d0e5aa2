// SPDX-License-Identifier: MIT
// Every fault kind the simulator injects, over TCP and RTU: the harness recovers, or stops safely with a clear
// message — and the coils end at zero in every case.
#include <optional>

#include <catch2/catch.hpp>

#include "cage/sim/faults.hpp"
#include "common/errors.hpp"
#include "tests/cage/sim_fixture.hpp"

using namespace hh::cage;
using Catch::Matchers::Contains;

namespace {

struct Outcome {
  std::optional<FieldResult> result;
  std::string error;  // HardwareError message, if it stopped
  test::EventLog log;
  sim::SimStats stats;
  bool coils_at_zero = false;
  double true_field_error_uT = 0;
};

// Builds the cage, then arms `fault` relative to the requests the target has seen so far (so that it strikes
// during the set point, not during start-up), applies one set point that switches every polarity, and closes.
Outcome run_with(sim::FaultSpec fault, bool rtu, int requests_into_set_point = 0) {
  hh::VirtualClock clock;
  CageConfig config = test::example_config();
  config.bus.response_timeout_s = 0.1;
  sim::ServeOptions serve;
  serve.tcp = !rtu;
  serve.rtu = rtu;
  sim::SimulatedCage sim(config, test::exact_parameters(), clock, serve);
  Outcome out;
  {
    Cage cage(sim.client_config(config, rtu), clock, out.log.sink());
    const int unit = fault.target == "relay" ? sim::unit_relay_board : fault.target[0] - 'x' + 1;
    fault.after_requests = static_cast<int>(sim.stats().units[unit].requests) + requests_into_set_point;
    sim.add_fault(fault);
    try {
      out.result = cage.apply_field(Eigen::Vector3d(-20, 30, 40));
      out.true_field_error_uT = (sim.true_field_uT(clock.now_s()) - out.result->predicted_field_uT).norm();
    } catch (const hh::HardwareError& e) {
      out.error = e.what();
    }
  }
  out.stats = sim.stats();
  out.coils_at_zero = sim.true_coil_currents_A(clock.now_s() + 1).cwiseAbs().maxCoeff() < 1e-6;
  CHECK(out.stats.physics.hot_switches == 0);
  CHECK(out.stats.physics.both_pairs_closed == 0);
  return out;
}

sim::FaultSpec fault(sim::FaultKind kind, const std::string& target, int count = 1) {
  sim::FaultSpec f;
  f.kind = kind;
  f.target = target;
  f.count = count;
  return f;
}

}  // namespace

TEST_CASE("no reply for a few requests: retried, recovered", "[cage][fault]") {
  for (const bool rtu : {false, true}) {
    INFO((rtu ? "RTU" : "TCP"));
    const Outcome o = run_with(fault(sim::FaultKind::no_reply, "y", 2), rtu, 2);
    REQUIRE(o.result);
    CHECK(o.error.empty());
    CHECK(o.true_field_error_uT < 1e-6);
    CHECK(o.result->bus_retries == 2);
    CHECK(o.log.count(EventKind::retry) == 2);
    CHECK(o.log.mentions("supply y"));
    CHECK(o.log.mentions("no reply within the response timeout"));
    CHECK(o.stats.units.at(2).faults.at("no_reply") == 2);
    CHECK(o.coils_at_zero);
  }
}

TEST_CASE("a late reply: timed out, retried on a fresh link, recovered", "[cage][fault]") {
  for (const bool rtu : {false, true}) {
    INFO((rtu ? "RTU" : "TCP"));
    sim::FaultSpec f = fault(sim::FaultKind::late_reply, "x", 1);
    f.delay_s = 0.3;  // three response timeouts late
    const Outcome o = run_with(f, rtu, 3);
    REQUIRE(o.result);
    CHECK(o.true_field_error_uT < 1e-6);
    CHECK(o.result->bus_retries >= 1);
    CHECK(o.coils_at_zero);
  }
}

TEST_CASE("a corrupted reply (bad CRC, a broken MBAP transaction id over TCP): retried, recovered", "[cage][fault]") {
  const Outcome rtu = run_with(fault(sim::FaultKind::bad_crc, "z", 2), true, 1);
  REQUIRE(rtu.result);
  CHECK(rtu.result->bus_retries == 2);
  CHECK(rtu.log.mentions("Invalid CRC"));
  CHECK(rtu.coils_at_zero);
  const Outcome tcp = run_with(fault(sim::FaultKind::bad_crc, "z", 2), false, 1);
  REQUIRE(tcp.result);
  CHECK(tcp.result->bus_retries == 2);
  CHECK(tcp.log.mentions("Invalid data"));
  CHECK(tcp.coils_at_zero);
}

TEST_CASE("a dropped link (TCP connection closed, serial port vanished and back): reconnected, recovered",
          "[cage][fault]") {
  for (const bool rtu : {false, true}) {
    INFO((rtu ? "RTU" : "TCP"));
    const Outcome o = run_with(fault(sim::FaultKind::drop_connection, "relay"), rtu, 2);
    INFO(o.error << "\n" << o.log.text());
    REQUIRE(o.result);
    CHECK(o.true_field_error_uT < 1e-6);
    CHECK(o.log.count(EventKind::reconnect) >= 1);
    CHECK(o.stats.units.at(10).faults.at("drop_connection") == 1);
    CHECK(o.coils_at_zero);
  }
}

TEST_CASE("an exception reply: reported with the register and the code, safe stop", "[cage][fault]") {
  sim::FaultSpec f = fault(sim::FaultKind::exception, "y", 1);
  f.code = 4;
  const Outcome o = run_with(f, false, 0);
  CHECK_FALSE(o.result);
  CHECK_THAT(o.error, Contains("supply y (tcp:127.0.0.1:") &&
                          Contains("?unit=2): exception 04 (server device failure) in reply to "
                                   "read of holding registers 8..18"));
  CHECK(o.log.count(EventKind::retry) == 0);  // an exception is an answer: not retried
  CHECK(o.log.mentions("safe stop (set point refused or failed): outputs off, relays open"));
  CHECK(o.coils_at_zero);
}

TEST_CASE("a supply trip: safe stop, the protection named", "[cage][fault]") {
  for (const bool rtu : {false, true}) {
    INFO((rtu ? "RTU" : "TCP"));
    const Outcome o = run_with(fault(sim::FaultKind::trip, "z"), rtu, 3);
    CHECK_FALSE(o.result);
    CHECK_THAT(o.error, Contains("supply z tripped: OCP (protection register 2)"));
    CHECK(o.stats.physics.trips == 1);
    CHECK(o.coils_at_zero);
  }
}

TEST_CASE("a frozen read-back: settle timeout, retry, then a safe stop with the diagnosis", "[cage][fault]") {
  const Outcome o = run_with(fault(sim::FaultKind::frozen_readback, "x", 0), false, 0);
  CHECK_FALSE(o.result);
  CHECK_THAT(o.error,
             Contains("did not settle within 3 s") && Contains("axis x reads back +0.0000 A for -0.7960 A set"));
  CHECK(o.log.count(EventKind::timeout) == 2);  // the first attempt and the retry
  CHECK(o.log.mentions("re-writing the set points (settle retry 1/1)"));
  CHECK(o.coils_at_zero);
}

TEST_CASE("a supply that stays silent: the others switched off, its relays opened, and the message says so",
          "[cage][fault]") {
  for (const bool rtu : {false, true}) {
    INFO((rtu ? "RTU" : "TCP"));
    const Outcome o = run_with(fault(sim::FaultKind::no_reply, "y", 0), rtu, 3);
    CHECK_FALSE(o.result);
    CHECK_THAT(o.error, Contains("supply y") && Contains("no valid reply"));
    CHECK_THAT(o.error,
               Contains("supply y could not be switched off; its relays are open, so the coil carries no current, "
                        "but switch the supply off by hand"));
    CHECK(o.coils_at_zero);  // y's supply is still on, but its H-bridge is open
  }
}

TEST_CASE("faults are read from files and flags, strictly", "[cage][fault]") {
  const sim::FaultSpec f =
      sim::parse_fault_flag("kind=late_reply,target=relay,after_requests=10,count=3,delay_s=0.5");
  CHECK(f.kind == sim::FaultKind::late_reply);
  CHECK(f.target == "relay");
  CHECK(f.after_requests == 10);
  CHECK(f.count == 3);
  CHECK(f.delay_s == 0.5);
  CHECK_THROWS_WITH(sim::parse_fault_flag("kind=trip,target=x,count=2"),
                    Contains("key 'count': has no meaning for kind = \"trip\""));
  CHECK_THROWS_WITH(sim::parse_fault_flag("kind=melt"), Contains("'melt' is not one of: no_reply"));
  CHECK_THROWS_WITH(sim::parse_fault_flag("kind=exception,code=0"),
                    Contains("key 'code': must be in [1, 255], got 0"));
  CHECK_THROWS_WITH(sim::parse_fault_flag("kind"), Contains("is not key=value"));
  const auto doc = hh::TomlDocument::parse(
      "[[fault]]\nkind = \"no_reply\"\ntarget = \"y\"\ncount = 0\n[[fault]]\nkind = \"trip\"\ntarget = "
      "\"z\"\nprotection = \"ovp\"\n",
      "faults.toml");
  std::vector<sim::FaultSpec> faults;
  for (const auto& t : doc.root().sections("fault")) faults.push_back(sim::parse_fault(t));
  REQUIRE(faults.size() == 2);
  CHECK(faults[0].count == 0);
  CHECK(faults[1].protection == "ovp");
  const auto bad = hh::TomlDocument::parse("[[fault]]\nkind = \"trip\"\ntarget = \"relay\"\n", "faults.toml");
  CHECK_THROWS_WITH(sim::parse_fault(bad.root().sections("fault")[0]),
                    Contains("faults.toml:3: key 'fault[0].target': a relay board cannot trip"));
}
