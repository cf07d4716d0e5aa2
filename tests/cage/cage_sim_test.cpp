// SPDX-License-Identifier: MIT
// The driver against the simulated cage over real Modbus traffic (loopback TCP and a pty pair), in virtual time.
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <string>
#include <thread>
#include <vector>

#include <arpa/inet.h>
#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include "cage/modbus_bus.hpp"
#include "common/errors.hpp"
#include "common/stop_signal.hpp"
#include "fuzz/loopback_stream.hpp"
#include "tests/cage/sim_fixture.hpp"

using namespace hh::cage;
using Catch::Matchers::Contains;
using hh::VirtualClock;

namespace {

// Set-point writes of one axis never step faster than the slew limit: |ΔI| <= max_slew × Δt since the last step.
void check_slew(const std::vector<sim::SimEvent>& events, int axis, double max_slew) {
  const sim::SimEvent* last = nullptr;
  int steps = 0;
  for (const auto& e : events) {
    if (e.axis != axis || (e.what != "set_point" && e.what != "output")) continue;
    if (last && e.current_set_A != last->current_set_A) {
      INFO("axis " << axis << " at t = " << e.time_s << ": " << last->current_set_A << " A -> " << e.current_set_A
                   << " A");
      CHECK(std::abs(e.current_set_A - last->current_set_A) <=
            max_slew * (e.time_s - last->time_s) * (1 + 1e-9) + 1e-12);
      ++steps;
    }
    last = &e;
  }
  CHECK(steps > 0);
}

}  // namespace

TEST_CASE("apply_field over loopback TCP reaches the commanded field and de-energises", "[cage][sim][tcp]") {
  VirtualClock clock(1000.0);
  const CageConfig config = test::example_config();
  sim::SimulatedCage sim(config, test::exact_parameters(), clock);
  test::EventLog log;
  {
    Cage cage(sim.client_config(config), clock, log.sink());
    CHECK(cage.identities()[0].model == "Riden RD6006 (id 60062)");
    CHECK(cage.identities()[0].detail == "serial 00123456, firmware 1.40");
    const Eigen::Vector3d b(20.0, -35.0, 42.0);
    const FieldResult r = cage.apply_field(b);
    const Eigen::Vector3d truth = sim.true_field_uT(clock.now_s());
    // The true field is the model's prediction for the quantised currents (exact simulation)...
    CHECK((truth - r.predicted_field_uT).norm() < 1e-6);
    // ...within the RD6006's 1 mA step of the command (≈ 0.05 µT per axis, half a step at most).
    CHECK((truth - b).cwiseAbs().maxCoeff() < 0.5 * 0.001 * 50.3 * 1.05);
    for (int k = 0; k < 3; ++k) CHECK(std::abs(r.readback_currents_A(k) - r.currents_A(k)) <= 0.004);
    CHECK(r.axes[0].readback.regulation == Regulation::cc);
    CHECK(r.polarity_switches == 3);  // from open: every axis closes a pair
    CHECK(r.axes[1].polarity_sign == -1);
    CHECK(r.settled_s - r.commanded_s >= config.limits.settle_hold_s);
    // The first read can come no sooner than the Riden's query interval after the last write.
    CHECK(r.settle_time_s >= 0.12 - 1e-9);
    CHECK(r.settle_time_s < 0.5);
    CHECK(cage.may_be_energised());
  }
  CHECK(test::all_off(sim));
  CHECK(sim.stats().physics.hot_switches == 0);
  CHECK(sim.stats().physics.both_pairs_closed == 0);
  CHECK(log.mentions("safe stop (cage closed): outputs off, relays open"));
}

TEST_CASE("RTU over a pty pair, with Riden RD6006, RD6012 and Hanmatek HM310P profiles", "[cage][sim][rtu]") {
  VirtualClock clock;
  CageConfig config = test::example_config();
  config.axes[1].profile = *builtin_profile("riden-rd6012");
  config.axes[2].profile = *builtin_profile("hm310p");
  config.axes[2].min_query_interval_s = 0.03;
  config.limits.settle_tolerance_A = 0.02;  // the RD6012 reads back in 10 mA steps
  sim::ServeOptions serve;
  serve.tcp = false;
  serve.rtu = true;
  sim::SimulatedCage sim(config, test::exact_parameters(), clock, serve);
  CHECK(sim.rtu_device().starts_with("/dev/pts/"));
  {
    Cage cage(sim.client_config(config, true), clock);
    CHECK(cage.identities()[1].model == "Riden RD6012 (id 60122)");
    CHECK(cage.identities()[2].model == "Hanmatek HM310P (model 3010)");
    const FieldResult r = cage.apply_field(Eigen::Vector3d(-30, 25, 60));
    CHECK((sim.true_field_uT(clock.now_s()) - r.predicted_field_uT).norm() < 1e-6);
    CHECK(r.currents_A(1) == Approx(std::round(r.currents_A(1) * 100) / 100));  // 10 mA steps on the RD6012
    // The HM310P has no CV/CC register: CC is inferred (current at its set point, voltage below).
    CHECK(r.axes[2].readback.regulation == Regulation::cc);
    CHECK(r.axes[2].readback.regulation_inferred);
    CHECK_FALSE(r.axes[0].readback.regulation_inferred);
    const FieldResult s = cage.apply_field(Eigen::Vector3d(30, -25, -40));
    CHECK((sim.true_field_uT(clock.now_s()) - s.predicted_field_uT).norm() < 1e-6);
    CHECK(s.polarity_switches == 3);
  }
  CHECK(test::all_off(sim));
  CHECK(sim.stats().physics.hot_switches == 0);
}

TEST_CASE("polarity changes only at zero current: ramp down, output off, decay, open all, close the new pair",
          "[cage][sim][polarity]") {
  VirtualClock clock;
  const CageConfig config = test::example_config();
  sim::SimulatedCage sim(config, test::exact_parameters(), clock);
  const Eigen::Vector3d ambient = config.ambient_uT();
  {
    Cage cage(sim.client_config(config), clock);
    cage.apply_field(ambient + Eigen::Vector3d(60, 0, 0));  // x positive (≈ +1.26 A)
    const double before = clock.now_s();
    cage.apply_field(ambient + Eigen::Vector3d(-60, 0, 0));  // x negative
    // Walk the simulator's log of axis x from the reversal on.
    std::vector<sim::SimEvent> x;
    for (const auto& e : sim.events())
      if (e.axis == 0 && e.time_s >= before) x.push_back(e);
    std::vector<std::string> relay_states;
    bool output_off_seen = false;
    double current_before_ramp = 0;
    for (const auto& e : x) {
      if (e.what == "set_point" && relay_states.empty()) current_before_ramp = e.current_set_A;
      if (e.what == "output" && !e.output) output_off_seen = true;
      if (e.what == "relays") {
        CHECK(output_off_seen);                    // output off before any relay moves
        CHECK(std::abs(e.coil_current_A) < 1e-4);  // the coil has let go (decay waited, read back)
        relay_states.push_back(e.circuit == sim::Circuit::open       ? "open"
                               : e.circuit == sim::Circuit::negative ? "negative"
                               : e.circuit == sim::Circuit::positive ? "positive"
                                                                     : "short");
      }
    }
    CHECK(current_before_ramp == 0);  // the ramp reached zero before the switch
    CHECK(relay_states == std::vector<std::string>{"open", "negative"});
    CHECK(sim.circuit(0) == sim::Circuit::negative);
    CHECK(sim.true_coil_currents_A(clock.now_s())(0) < -1.2);
    check_slew(sim.events(), 0, config.limits.max_slew_A_per_s);
  }
  CHECK(sim.stats().physics.hot_switches == 0);
  CHECK(sim.stats().physics.both_pairs_closed == 0);
  CHECK(test::all_off(sim));
}

TEST_CASE("currents ramp within the slew limit, up, down and in the safe stop", "[cage][sim][slew]") {
  VirtualClock clock;
  CageConfig config = test::example_config();
  config.limits.max_slew_A_per_s = 1.5;
  // No query pacing: the slew limit alone must space the steps (the Riden's pacing would hide a fault here).
  for (auto& axis : config.axes) axis.min_query_interval_s = 0;
  sim::SimulatedCage sim(config, test::exact_parameters(), clock);
  {
    Cage cage(sim.client_config(config), clock);
    const double t0 = clock.now_s();
    cage.apply_field(Eigen::Vector3d(120, 60, -20));  // x ≈ 2.15 A: at 1.5 A/s the ramp takes ≥ 1.43 s
    CHECK(clock.now_s() - t0 >= 2.15 / 1.5);
    cage.apply_field(Eigen::Vector3d(20, 60, -20));
  }
  for (int axis = 0; axis < 3; ++axis) check_slew(sim.events(), axis, 1.5);
  CHECK(test::all_off(sim));
}

TEST_CASE("an exception after energising (an infeasible set point) de-energises before it leaves", "[cage][sim]") {
  VirtualClock clock;
  const CageConfig config = test::example_config();
  sim::SimulatedCage sim(config, test::exact_parameters(), clock);
  Cage cage(sim.client_config(config), clock);
  cage.apply_field(Eigen::Vector3d(30, 30, 30));
  CHECK_FALSE(test::all_off(sim));
  CHECK_THROWS_AS(cage.apply_field(Eigen::Vector3d(200, 0, 0)), hh::InputError);
  CHECK(test::all_off(sim));
  CHECK_FALSE(cage.may_be_energised());
  // ...and the cage can be used again.
  cage.apply_field(Eigen::Vector3d(10, 0, 0));
  CHECK_FALSE(test::all_off(sim));
  cage.de_energise();
  CHECK(test::all_off(sim));
}

TEST_CASE("a cage found energised at start (after a crash) is ramped down within the slew limit", "[cage][sim]") {
  VirtualClock clock;
  const CageConfig config = test::example_config();
  sim::SimulatedCage sim(config, test::exact_parameters(), clock);
  {
    // What a crashed program left behind: x at 2.5 A on its positive pair.
    ModbusBus bus(sim.client_config(config).axes[0].endpoint, config.bus, clock);
    bus.write_coil(sim::unit_relay_board, 0, true, "test");
    bus.write_coil(sim::unit_relay_board, 1, true, "test");
    bus.write_registers(sim::unit_x, 8, {1000, 2500}, "test");  // 10.00 V, 2.500 A
    bus.write_register(sim::unit_x, 18, 1, "test");
  }
  clock.advance_s(1);
  CHECK(sim.true_coil_currents_A(clock.now_s())(0) == Approx(2.5));
  test::EventLog log;
  Cage cage(sim.client_config(config), clock, log.sink());
  CHECK(log.mentions("supply x found with its output on (2.500 A set, 2.500 A out) at start: ramping it down"));
  CHECK(test::all_off(sim));
  check_slew(sim.events(), 0, config.limits.max_slew_A_per_s);
  CHECK(sim.stats().physics.hot_switches == 0);
}

TEST_CASE("a supply that is not the configured model is refused before anything is written", "[cage][sim]") {
  VirtualClock clock;
  const CageConfig config = test::example_config();
  sim::SimulatedCage sim(config, test::exact_parameters(), clock);  // serves three RD6006
  CageConfig wrong = sim.client_config(config);
  wrong.axes[1].profile = *builtin_profile("riden-rd6018");
  CHECK_THROWS_WITH(Cage(wrong, clock),
                    Contains(wrong.axes[1].where_profile) && Contains("profile riden-rd6018 expects model code "
                                                                      "60180..60189, but supply y at unit 2 "
                                                                      "reports Riden RD6006 (id 60062)"));
  CHECK_THROWS_AS(Cage(wrong, clock), hh::InputError);
  for (const auto& e : sim.events()) CHECK(e.what != "set_point");
}

TEST_CASE("SIGINT during a hold: StopRequested after the safe stop", "[cage][sim][signal]") {
  VirtualClock clock;
  const CageConfig config = test::example_config();
  sim::SimulatedCage sim(config, test::exact_parameters(), clock);
  hh::stop_signal::reset();
  Cage cage(sim.client_config(config), clock);
  cage.apply_field(Eigen::Vector3d(10, 40, -30));
  CHECK(test::hold_until_signal(cage, SIGINT) == SIGINT);
  CHECK(test::all_off(sim));
  // A stop requested before a set point: nothing is energised.
  CHECK_THROWS_AS(cage.apply_field(Eigen::Vector3d(10, 0, 0)), hh::StopRequested);
  CHECK(test::all_off(sim));
  hh::stop_signal::reset();
}

TEST_CASE("a bipolar generic supply drives negative current without relays", "[cage][sim][generic]") {
  VirtualClock clock;
  CageConfig config = test::example_config();
  SupplyProfile p;
  p.name = "generic";
  p.model_name = "bipolar amplifier";
  p.id_register = 0;
  p.id_min = p.id_max = 4242;
  p.voltage_set = 100;
  p.current_set = 101;
  p.output_enable = 102;
  p.voltage_out = 300;
  p.current_out = 301;
  p.measurement_function = 4;
  p.write_multiple = false;
  p.signed_current = true;
  p.max_voltage_V = 20;
  p.max_current_A = 5;
  p.min_query_interval_s = 0.05;
  config.axes[2].profile = p;
  config.axes[2].polarity = PolarityMethod::bipolar;
  config.axes[2].relays.reset();
  config.axes[2].min_query_interval_s = 0.05;
  sim::SimulatedCage sim(config, test::exact_parameters(), clock);
  {
    Cage cage(sim.client_config(config), clock);
    const FieldResult r = cage.apply_field(Eigen::Vector3d(0, 0, -80));
    CHECK(r.currents_A(2) < -1.2);
    CHECK(r.readback_currents_A(2) == Approx(r.currents_A(2)).margin(0.004));
    CHECK((sim.true_field_uT(clock.now_s()) - r.predicted_field_uT).norm() < 1e-6);
    const FieldResult s = cage.apply_field(Eigen::Vector3d(0, 0, 50));
    CHECK(s.currents_A(2) > 1.0);
    CHECK(s.polarity_switches == 0);                  // z passed through zero on its own; x and y kept their pairs
    CHECK(sim.circuit(2) == sim::Circuit::positive);  // no relays: always connected
  }
  CHECK_FALSE(sim.supply_state(2).output);
  CHECK(sim.true_coil_currents_A(clock.now_s() + 1).cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE(
    "the true field is readable from another thread while the cage works, and the truth differs from the "
    "configuration by the simulation parameters",
    "[cage][sim][truth]") {
  VirtualClock clock(50);
  const CageConfig config = test::example_config();
  sim::SimParameters params;  // the default simulation
  sim::SimulatedCage sim(config, params, clock);
  const sim::SimulatedCageTruth& truth = sim.truth();
  CHECK(truth.ambient_base_uT.isApprox(config.ambient_uT() + Eigen::Vector3d(0.35, -0.25, 0.15)));
  const double scale = config.coil_matrix_uT_per_A.diagonal().mean() * 0.003;
  const double deviation = (truth.coil_matrix_uT_per_A - config.coil_matrix_uT_per_A).cwiseAbs().maxCoeff();
  CHECK(deviation > 0);
  CHECK(deviation < 5 * scale);
  // Drift: amplitude 5 nT, period 1800 s, measured from the simulator's start.
  CHECK((truth.ambient_uT(50) - truth.ambient_base_uT).cwiseAbs().maxCoeff() <= 0.005);
  CHECK((truth.ambient_uT(50 + 1800) - truth.ambient_uT(50)).norm() < 1e-12);

  std::atomic<bool> done{false};
  std::atomic<int> samples{0};
  std::thread sensor([&] {
    while (!done) {
      const Eigen::Vector3d b = sim.true_field_uT(clock.now_s());
      if (!b.allFinite()) break;
      ++samples;
    }
  });
  {
    Cage cage(sim.client_config(config), clock);
    for (int i = 0; i < 5; ++i) cage.apply_field(Eigen::Vector3d(10.0 * i, -5.0 * i, 20));
  }
  done = true;
  sensor.join();
  CHECK(samples > 0);
  CHECK(test::all_off(sim));
}

TEST_CASE("simulated supplies: OCP trips, CV at the compliance limit, a short when both pairs close",
          "[cage][sim][physics]") {
  VirtualClock clock;
  const CageConfig config = test::example_config();
  sim::SimulatedCage sim(config, test::exact_parameters(), clock);
  ModbusBus bus(sim.client_config(config).axes[0].endpoint, config.bus, clock);
  auto read_x = [&] { return bus.read_registers(sim::unit_x, 3, 8, 11, "test"); };  // 8 V_SET ... 18 output
  // x on its positive pair, 10 V compliance, 1 A: CC (1 A × 3.3 Ω < 10 V).
  bus.write_coil(sim::unit_relay_board, 0, true, "test");
  bus.write_coil(sim::unit_relay_board, 1, true, "test");
  bus.write_registers(sim::unit_x, 8, {1000, 1000}, "test");
  bus.write_register(sim::unit_x, 18, 1, "test");
  clock.advance_s(0.5);
  auto r = read_x();
  CHECK(r[3] == 1000);  // I_OUT 1.000 A
  CHECK(r[2] == 330);   // V_OUT 3.30 V
  CHECK(r[9] == 1);     // CC
  // Compliance 2 V: the coil takes 2 / 3.3 = 0.606 A, and the supply is in CV.
  bus.write_registers(sim::unit_x, 8, {200, 1000}, "test");
  clock.advance_s(0.5);
  r = read_x();
  CHECK(r[3] == 606);
  CHECK(r[2] == 200);
  CHECK(r[9] == 0);
  // The supply's own OCP (M0, register 83) below the set current: it trips, output off, register 16 = 2.
  bus.write_registers(sim::unit_x, 8, {1000, 1000}, "test");
  bus.write_register(sim::unit_x, 83, 800, "test");
  clock.advance_s(0.5);
  r = read_x();
  CHECK(r[8] == 2);   // protection: OCP
  CHECK(r[10] == 0);  // output off
  CHECK(r[3] == 0);
  // Switching on again clears the trip (with OCP back up); then both pairs closed short the supply: it trips.
  bus.write_register(sim::unit_x, 83, 6200, "test");
  bus.write_register(sim::unit_x, 18, 1, "test");
  clock.advance_s(0.5);
  CHECK(read_x()[8] == 0);
  bus.write_coil(sim::unit_relay_board, 2, true, "test");
  bus.write_coil(sim::unit_relay_board, 3, true, "test");
  CHECK(read_x()[8] == 2);
  CHECK(sim.stats().physics.both_pairs_closed == 1);
  CHECK(sim.stats().physics.trips == 2);
  CHECK(sim.stats().physics.hot_switches == 1);  // the shorting relay closed on a live coil, and the log says so
}

TEST_CASE("a coil whose resistance is above the configured value settles in CV: timeout, and with \"abort\" no retry",
          "[cage][sim][limits]") {
  VirtualClock clock;
  CageConfig config = test::example_config();
  config.limits.on_settle_timeout = OnSettleTimeout::abort;
  config.limits.settle_retries = 0;
  sim::SimParameters params = test::exact_parameters();
  sim::SimulatedCage sim(config, params, clock);
  CageConfig client = sim.client_config(config);
  client.axes[1].coil_resistance_ohm = 1.0;  // the cage believes 1 Ω: its compliance is too low for the real 3.2 Ω
  client.limits.compliance_margin_V = 0.5;
  test::EventLog log;
  Cage cage(client, clock, log.sink());
  CHECK_THROWS_WITH(cage.apply_field(config.ambient_uT() + Eigen::Vector3d(0, 60, 0)),
                    Contains("axis y reads back") && Contains("reads CV at") &&
                        Contains("coil resistance above the configured 1 Ω"));
  CHECK(log.count(EventKind::timeout) == 1);
  CHECK_FALSE(log.mentions("settle retry"));
  CHECK(test::all_off(sim));
}

TEST_CASE("the simulator checks the address it binds, not the name it was given", "[cage][sim][tcp][hostile]") {
  // Issue 15: the host name was checked ("127." prefix) and then resolved; a name that resolves elsewhere bound
  // there. The check is now on the resolved address: 0.0.0.0 (every interface) is refused unless asked for.
  VirtualClock clock(1000.0);
  const CageConfig config = test::example_config();
  sim::ServeOptions anywhere;
  anywhere.tcp_host = "0.0.0.0";
  CHECK_THROWS_WITH(sim::SimulatedCage(config, test::exact_parameters(), clock, anywhere),
                    Contains("'0.0.0.0' resolves to 0.0.0.0, not a loopback address"));
  CHECK_THROWS_AS(sim::SimulatedCage(config, test::exact_parameters(), clock, anywhere), hh::InputError);
  // 127.1 is a loopback address however it is spelt. (Not "localhost": a fresh machine's /etc/hosts may lack it,
  // and the tests must not depend on the resolver's files.)
  for (const char* host : {"127.1", "127.0.0.1"}) {
    INFO(host);
    sim::ServeOptions loop;
    loop.tcp_host = host;
    const sim::SimulatedCage sim(config, test::exact_parameters(), clock, loop);
    CHECK(sim.tcp_port() > 0);
  }
  anywhere.loopback_only = false;  // --bind-any
  const sim::SimulatedCage open(config, test::exact_parameters(), clock, anywhere);
  CHECK(open.tcp_port() > 0);
}

TEST_CASE("requests the simulator refuses do not stall it: each exception reply comes at once",
          "[cage][sim][tcp][hostile][fuzz]") {
  // fuzz/corpus/modbus_server/illegal_functions.bin (a libFuzzer finding): libmodbus sleeps its response timeout
  // (0.5 s) before replying "illegal function" to a request it cannot parse, on the server's only thread; ten
  // such frames kept every client of `harness sim` waiting 5 s.
  VirtualClock clock(1000.0);
  const sim::SimulatedCage cage(test::example_config(), test::exact_parameters(), clock);
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  REQUIRE(fd >= 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(cage.tcp_port()));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  REQUIRE(::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0);
  const auto start = std::chrono::steady_clock::now();
  for (std::uint8_t id = 0; id < 10; ++id) {
    // MBAP: transaction id, protocol 0, length 2, unit 1; function 0x2B (not one the simulated devices know).
    const std::uint8_t frame[] = {0, id, 0, 0, 0, 2, 1, 0x2B};
    REQUIRE(::send(fd, frame, sizeof frame, MSG_NOSIGNAL) == static_cast<ssize_t>(sizeof frame));
    std::uint8_t reply[9] = {};
    std::size_t got = 0;
    while (got < sizeof reply) {
      pollfd p{fd, POLLIN, 0};
      REQUIRE(::poll(&p, 1, 3000) == 1);
      const ssize_t n = ::recv(fd, reply + got, sizeof reply - got, 0);
      REQUIRE(n > 0);
      got += static_cast<std::size_t>(n);
    }
    CHECK(reply[1] == id);
    CHECK(reply[7] == 0xAB);  // the function with the exception bit
    CHECK(reply[8] == 0x01);  // illegal function
  }
  ::close(fd);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CHECK(seconds < 2.0);  // 5 s and more before
}

TEST_CASE("the fuzz target's client takes a signal for a signal, not for a silent server", "[cage][sim][tcp][fuzz]") {
  // The open finding of fuzz_modbus_server ("a connection neither answered nor closed within 5 s, after a few
  // thousand inputs") was its client's: libFuzzer's -timeout is a SIGALRM every 6 s, and the client took poll's
  // EINTR for a silent server. Here the alarm comes every millisecond; each exchange must still end with the
  // server's reply and its close.
  VirtualClock clock(1000.0);
  const sim::SimulatedCage cage(test::example_config(), test::exact_parameters(), clock);
  struct sigaction action {};
  struct sigaction previous {};
  action.sa_handler = [](int) {};
  sigemptyset(&action.sa_mask);
  REQUIRE(::sigaction(SIGALRM, &action, &previous) == 0);
  const itimerval every_ms{{0, 1000}, {0, 1000}};
  const itimerval off{};
  REQUIRE(::setitimer(ITIMER_REAL, &every_ms, nullptr) == 0);
  int answered = 0;
  std::string first_failure;
  for (int k = 0; k < 300; ++k) {
    const auto id = static_cast<std::uint8_t>(k);
    // MBAP (transaction id, protocol 0, length 6, unit 1), FC 03: two holding registers from address 0.
    const std::uint8_t request[] = {0, id, 0, 0, 0, 6, 1, 3, 0, 0, 0, 2};
    const auto r = hh::fuzz::exchange_stream(cage.tcp_port(), request, sizeof request, std::chrono::seconds(5));
    const bool ok = r.end == hh::fuzz::StreamEnd::closed && r.replies.size() == 13 && r.replies[1] == id &&
                    r.replies[7] == 3 && r.replies[8] == 4;
    if (ok) ++answered;
    if (!ok && first_failure.empty())
      first_failure = fmt::format("exchange {}: end {}, {} bytes back", k, static_cast<int>(r.end), r.replies.size());
  }
  ::setitimer(ITIMER_REAL, &off, nullptr);
  ::sigaction(SIGALRM, &previous, nullptr);
  INFO(first_failure);
  CHECK(answered == 300);
}

TEST_CASE("a client that does not read its replies is dropped, the other clients are still answered",
          "[cage][sim][tcp][hostile][fuzz]") {
  // A stream of requests sent without reading the answers: once the socket buffers were full, the server's
  // blocking send held its only thread, and no other client was answered until that one went away.
  VirtualClock clock(1000.0);
  const CageConfig config = test::example_config();
  sim::SimulatedCage sim(config, test::exact_parameters(), clock);
  const int flood = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  REQUIRE(flood >= 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(sim.tcp_port()));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const int rc = ::connect(flood, reinterpret_cast<const sockaddr*>(&address), sizeof address);
  REQUIRE((rc == 0 || errno == EINPROGRESS));
  // 60 000 reads of 125 registers (720 kB out, 15.5 MB of replies): as much of it as the socket takes until it
  // stops taking more for 0.2 s, or the server drops the connection.
  std::vector<std::uint8_t> stream;
  for (int k = 0; k < 60000; ++k) {
    const std::uint8_t request[] = {
        static_cast<std::uint8_t>(k >> 8), static_cast<std::uint8_t>(k), 0, 0, 0, 6, 1, 3, 0, 0, 0, 125};
    stream.insert(stream.end(), std::begin(request), std::end(request));
  }
  std::size_t sent = 0;
  while (sent < stream.size()) {
    pollfd p{flood, POLLOUT, 0};
    if (::poll(&p, 1, 200) <= 0) break;
    const ssize_t n = ::send(flood, stream.data() + sent, stream.size() - sent, MSG_NOSIGNAL);
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
    if (n <= 0) break;  // dropped
    sent += static_cast<std::size_t>(n);
  }
  // The server works through them until it can send no more: wait until it stops (0.5 s without a request).
  auto served = [&] {
    const auto stats = sim.stats();
    return stats.units.count(sim::unit_x) ? stats.units.at(sim::unit_x).requests : 0;
  };
  std::uint64_t before = served();
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    const std::uint64_t now = served();
    if (now == before) break;
    before = now;
  }
  INFO(sent << " bytes of requests sent, " << before << " requests served");
  REQUIRE(before < 60000);  // (all served: the buffers held every reply, and the test shows nothing)
  // Another client is answered (the bus's 0.25 s timeout, three retries).
  const CageConfig client = sim.client_config(config);
  ModbusBus bus(client.axes[1].endpoint, client.bus, clock);
  std::vector<std::uint16_t> regs;
  CHECK_NOTHROW(regs = bus.read_registers(sim::unit_y, 3, 0, 2, "supply y"));
  CHECK(regs.size() == 2);
  // And the flooding client has been dropped: after the replies the buffers held, its stream ends.
  bool ended = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  std::vector<std::uint8_t> buffer(65536);
  while (!ended && std::chrono::steady_clock::now() < deadline) {
    pollfd p{flood, POLLIN, 0};
    if (::poll(&p, 1, 1000) <= 0) break;
    const ssize_t n = ::recv(flood, buffer.data(), buffer.size(), 0);
    ended = n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR);
  }
  ::close(flood);  // (before the fix, also what let the server's thread go, so that the cage could stop)
  CHECK(ended);
}

TEST_CASE("a client sending its frame a byte at a time holds no other client, its frame is answered when whole",
          "[cage][sim][tcp][hostile]") {
  // modbus_receive on the client's socket waited libmodbus's byte timeout (0.5 s) between two bytes, on the
  // server's only thread: 30 bytes 0.4 s apart kept another client of `harness sim` waiting 12 s.
  VirtualClock clock(1000.0);
  const CageConfig config = test::example_config();
  sim::SimulatedCage sim(config, test::exact_parameters(), clock);
  const int slow = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  REQUIRE(slow >= 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(sim.tcp_port()));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  REQUIRE(::connect(slow, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0);
  // FC 0x10 to supply X: two registers from 8 (V and I set) = 500, 0; 17 bytes, the last 6 sent 0.3 s apart.
  const std::uint8_t frame[] = {0, 7, 0, 0, 0, 11, 1, 16, 0, 8, 0, 2, 4, 0x01, 0xF4, 0, 0};
  std::atomic<bool> trickled{false};
  std::thread trickle([&] {
    ::send(slow, frame, 11, MSG_NOSIGNAL);
    for (std::size_t k = 11; k < sizeof frame; ++k) {
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      ::send(slow, frame + k, 1, MSG_NOSIGNAL);
    }
    trickled = true;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  // Meanwhile another client reads (the bus: 0.25 s timeout, three retries), at once.
  const CageConfig client = sim.client_config(config);
  ModbusBus bus(client.axes[1].endpoint, client.bus, clock);
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::uint16_t> regs;
  CHECK_NOTHROW(regs = bus.read_registers(sim::unit_y, 3, 0, 2, "supply y"));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CHECK(seconds < 1.0);  // the trickle takes 1.8 s
  CHECK_FALSE(trickled.load());
  trickle.join();
  // The slow frame, once whole, is answered: FC 0x10's echo of address and count.
  std::uint8_t reply[12] = {};
  std::size_t got = 0;
  while (got < sizeof reply) {
    pollfd p{slow, POLLIN, 0};
    if (::poll(&p, 1, 3000) != 1) break;
    const ssize_t n = ::recv(slow, reply + got, sizeof reply - got, 0);
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
  }
  ::close(slow);
  REQUIRE(got == sizeof reply);
  CHECK(reply[1] == 7);
  CHECK(reply[7] == 16);
  CHECK(reply[9] == 8);
  CHECK(reply[11] == 2);
  const auto events = sim.events();
  const auto last = std::find_if(events.rbegin(), events.rend(),
                                 [](const sim::SimEvent& e) { return e.axis == 0 && e.what == "set_point"; });
  REQUIRE(last != events.rend());
  CHECK(last->voltage_set_V == Approx(5.0));
}

TEST_CASE("the simulated HM310P accepts FC 0x10 writes as the device does, the driver still writes with FC 0x06",
          "[cage][sim][hm310p]") {
  VirtualClock clock;
  CageConfig config = test::example_config();
  for (auto& axis : config.axes) axis.profile = *builtin_profile("hm310p");
  sim::SimulatedCage sim(config, test::exact_parameters(), clock);
  const CageConfig client = sim.client_config(config);
  ModbusBus bus(client.axes[0].endpoint, client.bus, clock);
  // V set 0x0030, I set 0x0031 in one FC 0x10 request, as hobbyquaker/hanmatek-hm310p writes them.
  bus.write_registers(sim::unit_x, 0x0030, {1234, 567}, "supply x");
  const auto regs = bus.read_registers(sim::unit_x, 3, 0x0030, 2, "supply x");
  CHECK(regs[0] == 1234);
  CHECK(regs[1] == 567);
  // The physics took both set points from the one request.
  const auto events = sim.events();
  const auto last = std::find_if(events.rbegin(), events.rend(),
                                 [](const sim::SimEvent& e) { return e.axis == 0 && e.what == "set_point"; });
  REQUIRE(last != events.rend());
  CHECK(last->voltage_set_V == Approx(12.34));
  CHECK(last->current_set_A == Approx(0.567));
  // The driver's own set point goes out as single-register writes (the only codes the vendor documents).
  CHECK_FALSE(builtin_profile("hm310p")->write_multiple);
  // A generic map that declares write_multiple = false is still refused an FC 0x10.
  CageConfig generic = test::example_config();
  SupplyProfile g = *builtin_profile("riden-rd6006");
  g.family = SupplyFamily::generic;
  g.write_multiple = false;
  for (auto& axis : generic.axes) axis.profile = g;
  sim::SimulatedCage sim_generic(generic, test::exact_parameters(), clock);
  const CageConfig generic_client = sim_generic.client_config(generic);
  ModbusBus generic_bus(generic_client.axes[0].endpoint, generic_client.bus, clock);
  CHECK_THROWS_WITH(generic_bus.write_registers(sim::unit_x, 8, {100, 200}, "supply x"),
                    Contains("illegal function"));
}
