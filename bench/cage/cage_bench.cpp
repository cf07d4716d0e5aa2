// SPDX-License-Identifier: MIT
// bench_cage: the Modbus layer and the cage against the simulated cage.
//   build/bin/bench_cage --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// - Transactions per second over loopback TCP and over a pty (RTU): the driver's one-block status read of a Riden
//   (FC 0x03, registers 8..18) side by side with reading the same 11 registers one by one.
// - A whole set point (plan, ramp, polarity, settle) in virtual time: wall time per set point.
// - Settle time in simulated time against the coil's L/R bound τ·ln(ΔI / tolerance) for a step ΔI.
#include <cmath>
#include <memory>

#include <benchmark/benchmark.h>

#include "cage/cage.hpp"
#include "cage/modbus_bus.hpp"
#include "cage/sim/simulated_cage.hpp"

using namespace hh::cage;

namespace {

CageConfig example() { return load_cage_config(std::string(HARNESS_SOURCE_DIR) + "/cage/examples/sim.toml"); }

sim::SimParameters exact() { return sim::SimParameters::exact(); }

void reads(benchmark::State& state, bool rtu, bool block) {
  hh::SteadyClock clock;
  const CageConfig config = example();
  sim::ServeOptions serve;
  serve.tcp = !rtu;
  serve.rtu = rtu;
  sim::SimulatedCage sim(config, exact(), clock, serve);
  const CageConfig client = sim.client_config(config, rtu);
  ModbusBus bus(client.axes[0].endpoint, config.bus, clock);  // no query pacing: the simulator's own speed
  std::uint64_t transactions = 0;
  for (auto _ : state) {
    if (block) {
      benchmark::DoNotOptimize(bus.read_registers(sim::unit_x, 3, 8, 11, "bench"));
      ++transactions;
    } else {
      for (int r = 8; r <= 18; ++r) benchmark::DoNotOptimize(bus.read_registers(sim::unit_x, 3, r, 1, "bench"));
      transactions += 11;
    }
  }
  state.counters["transactions_per_s"] =
      benchmark::Counter(static_cast<double>(transactions), benchmark::Counter::kIsRate);
  state.counters["status_reads_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_StatusRead_TCP_Block(benchmark::State& s) { reads(s, false, true); }
void BM_StatusRead_TCP_OneByOne(benchmark::State& s) { reads(s, false, false); }
void BM_StatusRead_RTU_Block(benchmark::State& s) { reads(s, true, true); }
void BM_StatusRead_RTU_OneByOne(benchmark::State& s) { reads(s, true, false); }

// One set point of a sphere-sweep-like sequence, in virtual time over TCP: what a `--sim` campaign pays per point.
void BM_SetPoint_VirtualTime(benchmark::State& state) {
  hh::VirtualClock clock;
  const CageConfig config = example();
  sim::SimulatedCage sim(config, sim::SimParameters{}, clock);
  Cage cage(sim.client_config(config), clock);
  int i = 0;
  std::uint64_t before = cage.bus_stats().transactions;
  double virtual_s = 0;
  for (auto _ : state) {
    const double a = 0.61 * i, b = 0.37 * i++;
    const double t0 = clock.now_s();
    benchmark::DoNotOptimize(cage.apply_field(
        50.0 * Eigen::Vector3d(std::cos(a) * std::sin(b + 1), std::sin(a) * std::sin(b + 1), std::cos(b + 1))));
    virtual_s += clock.now_s() - t0;
  }
  state.counters["transactions_per_set_point"] =
      static_cast<double>(cage.bus_stats().transactions - before) / static_cast<double>(state.iterations());
  state.counters["virtual_s_per_set_point"] = virtual_s / static_cast<double>(state.iterations());
}

// A step of ΔI on axis x from zero (polarity already closed): simulated settle time vs the first-order bound.
void BM_SettleVsLR(benchmark::State& state) {
  hh::VirtualClock clock;
  CageConfig config = example();
  config.limits.max_slew_A_per_s = 1000;  // a step, not a ramp: compare with the coil alone
  if (state.range(1) == 0)                // unpaced: as if the supplies answered at any rate
    for (auto& axis : config.axes) axis.min_query_interval_s = 0;
  sim::SimParameters params = exact();
  sim::SimulatedCage sim(config, params, clock);
  Cage cage(sim.client_config(config), clock);
  const double step_A = static_cast<double>(state.range(0)) / 1000.0;
  const Eigen::Vector3d ambient = config.ambient_uT();
  const Eigen::Vector3d small = ambient + config.coil_matrix_uT_per_A.col(0) * 0.01;
  const Eigen::Vector3d big = ambient + config.coil_matrix_uT_per_A.col(0) * (0.01 + step_A);
  double settle = 0;
  int n = 0;
  for (auto _ : state) {
    cage.apply_field(small);
    settle += cage.apply_field(big).settle_time_s;
    ++n;
  }
  const auto& truth = sim.truth().supplies[0];
  const double bound = truth.tau_s() * std::log(step_A / config.limits.settle_tolerance_A);
  state.counters["settle_s"] = settle / n;
  state.counters["lr_bound_s"] = bound;
  state.counters["settle_over_bound"] = settle / n / bound;
}

}  // namespace

BENCHMARK(BM_StatusRead_TCP_Block)->Unit(benchmark::kMicrosecond)->MinTime(1.0)->UseRealTime();
BENCHMARK(BM_StatusRead_TCP_OneByOne)->Unit(benchmark::kMicrosecond)->MinTime(1.0)->UseRealTime();
BENCHMARK(BM_StatusRead_RTU_Block)->Unit(benchmark::kMicrosecond)->MinTime(1.0)->UseRealTime();
BENCHMARK(BM_StatusRead_RTU_OneByOne)->Unit(benchmark::kMicrosecond)->MinTime(1.0)->UseRealTime();
BENCHMARK(BM_SetPoint_VirtualTime)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
// Args: step in mA, paced (1: the Riden's 0.12 s query interval, 0: none).
BENCHMARK(BM_SettleVsLR)
    ->ArgsProduct({{100, 1000, 2000}, {1, 0}})
    ->ArgNames({"step_mA", "paced"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(20)
    ->UseRealTime();

BENCHMARK_MAIN();
