// SPDX-License-Identifier: MIT
// libFuzzer target: the simulated cage's Modbus/TCP server (a network server: `harness sim` answers whoever
// connects). Each input is sent as the byte stream of one client connection to a SimulatedCage serving on
// loopback — libmodbus framing, the register maps of the Riden, HM310P and relay-board models, the physics
// behind them — and the connection is read until the server closes it (fuzz/loopback_stream.hpp).
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "cage/sim/default_cage.hpp"
#include "cage/sim/sim_parameters.hpp"
#include "cage/sim/simulated_cage.hpp"
#include "common/clock.hpp"
#include "fuzz/loopback_stream.hpp"

namespace {

struct Server {
  hh::VirtualClock clock;
  std::unique_ptr<hh::cage::sim::SimulatedCage> cage;
  Server() {
    const hh::cage::CageConfig config = hh::cage::sim::default_cage_config();
    cage = std::make_unique<hh::cage::sim::SimulatedCage>(config, hh::cage::sim::SimParameters{}, clock);
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Server server;
  // A server that neither answers nor closes for 5 s has stalled: a finding (abort, so libFuzzer keeps the input;
  // the stall may depend on what earlier inputs left in the one long-lived simulator).
  const auto result = hh::fuzz::exchange_stream(server.cage->tcp_port(), data, size, std::chrono::seconds(5));
  if (result.end == hh::fuzz::StreamEnd::refused) {
    std::fprintf(stderr, "fuzz_modbus_server: the simulated cage refused a connection\n");
    std::abort();
  }
  if (result.end == hh::fuzz::StreamEnd::quiet) {
    std::fprintf(stderr, "fuzz_modbus_server: no reply and no close within 5 s (%zu bytes sent, %zu received)\n",
                 size, result.replies.size());
    std::abort();
  }
  return 0;
}
