// SPDX-License-Identifier: MIT
#pragma once
// Shared set-up for the cage tests: the example configuration (cage/examples/sim.toml) served by an in-process
// simulated cage on an ephemeral loopback port, in virtual time; a supply left on as a crashed run leaves it, and
// a supply that stops answering.
#include <chrono>
#include <csignal>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include "cage/cage.hpp"
#include "cage/cage_config.hpp"
#include "cage/modbus_bus.hpp"
#include "cage/modbus_supply.hpp"
#include "cage/relay_board.hpp"
#include "cage/sim/faults.hpp"
#include "cage/sim/simulated_cage.hpp"
#include "common/clock.hpp"
#include "common/errors.hpp"
#include "common/stop_signal.hpp"
#include "common/toml_config.hpp"

namespace hh::cage::test {

inline std::string example_path(const std::string& name) {
  return std::string(HARNESS_SOURCE_DIR) + "/cage/examples/" + name;
}

inline CageConfig example_config() { return load_cage_config(example_path("sim.toml")); }

// Parses a cage configuration from text (messages name `name`).
inline CageConfig config_from(const std::string& text, const std::string& name = "test.toml") {
  return parse_cage_config(TomlDocument::parse(text, name));
}

struct EventLog {
  std::vector<CageEvent> events;
  EventSink sink() {
    return [this](const CageEvent& e) { events.push_back(e); };
  }
  [[nodiscard]] int count(EventKind kind) const {
    int n = 0;
    for (const auto& e : events) n += e.kind == kind ? 1 : 0;
    return n;
  }
  [[nodiscard]] bool mentions(const std::string& text) const {
    for (const auto& e : events)
      if (e.message.find(text) != std::string::npos) return true;
    return false;
  }
  // One line per event, for a failing test's message.
  [[nodiscard]] std::string text() const {
    std::string out;
    for (const auto& e : events) out += e.source + ": " + e.message + "\n";
    return out;
  }
};

inline sim::SimParameters exact_parameters() { return sim::SimParameters::exact(); }

// Coils at zero: every supply off and every relay open.
inline bool all_off(const sim::SimulatedCage& sim) {
  for (int axis = 0; axis < 3; ++axis) {
    const auto s = sim.supply_state(axis);
    if (s.output || s.current_out_A != 0) return false;
    if (sim.circuit(axis) != sim::Circuit::open) return false;
  }
  return true;
}

// Leaves supply x on at `current_A` through its positive relay pair, as a crashed run would, using the true
// configuration (the supply's real scale).
inline void leave_x_on(const CageConfig& truth, VirtualClock& clock, double current_A) {
  ModbusBusPool pool(truth.bus, clock);
  const AxisConfig& x = truth.axes[0];
  ModbusRelayBoard board(truth.relay_boards[0], pool.bus(truth.relay_boards[0].endpoint));
  PolarityRelays relays(board, *x.relays, x.name);
  relays.close_pair(+1);
  ModbusSupply supply(x, pool.bus(x.endpoint), clock);
  supply.set_point(12.0, current_A);
  supply.set_output(true);
  clock.advance_s(0.5);  // the coil current settles
}

// Supply x answers nothing from its next request on, for good.
inline void silence_supply_x(sim::SimulatedCage& sim) {
  sim::FaultSpec f;
  f.kind = sim::FaultKind::no_reply;
  f.target = std::string(1, 'x');  // not = "x": GCC 12 -Wrestrict false positive (bug 105329)
  f.count = 0;
  f.after_requests = static_cast<int>(sim.stats().units[sim::unit_x].requests);
  sim.add_fault(f);
}

// Holds the cage until `signal` reaches this process, sent 100 ms in by another thread as an operator's Ctrl-C,
// `kill` or a closed terminal would send it (through stop_signal's real handlers). Returns the signal the
// StopRequested carried, 0 when the hold ended without one.
inline int hold_until_signal(Cage& cage, int signal) {
  hh::stop_signal::install();
  std::thread operator_([signal] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    ::kill(::getpid(), signal);
  });
  int got = 0;
  try {
    cage.hold(std::numeric_limits<double>::infinity());
  } catch (const hh::StopRequested& e) {
    got = e.signal;
  }
  operator_.join();
  return got;
}

}  // namespace hh::cage::test
