// SPDX-License-Identifier: MIT
// Google Benchmark: one sample read through the whole stack — driver, Mcp2221Bridge, 64-byte reports, the
// simulated MCP2221A, the chip model — for each chip and setting. Run: build/bin/bench_sensors
//   items_per_second    samples per wall-clock second: what the simulation costs (campaigns run in virtual time)
//   virtual_Hz          samples per Clock second with the given USB round trip per report: what a lab gets
//   chip_max_Hz         the chip's own maximum at these settings (conversions only)
//   of_chip_max         virtual_Hz / chip_max_Hz
//   reports_per_sample  HID command/reply pairs per sample
// .../usb_rt_ms:0 isolates the chip timing; :1 is a real MCP2221A's ~1 ms per command and reply.
#include <functional>
#include <memory>
#include <string>

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include "sensors/mmc5983_driver.hpp"
#include "sensors/rm3100_driver.hpp"
#include "sensors/sim/sim_bench.hpp"

using namespace hh;
using namespace hh::sensors;

namespace {

using DriverFactory = std::function<std::unique_ptr<Magnetometer>(I2cBus&, Clock&)>;

void read_bench(benchmark::State& state, const DriverFactory& make, double round_trip_s) {
  VirtualClock clock;
  sim::SensorSimConfig config;
  config.mcp2221.report_round_trip_s = round_trip_s;
  sim::SimBench bench(config, clock, sim::rotating_field(50.0, 120.0, 12.0));
  auto driver = make(bench.bus(), clock);
  driver->initialise();
  const double t0 = clock.now_s();
  const auto reports0 = bench.bus().reports_exchanged();
  std::int64_t n = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(driver->read());
    ++n;
  }
  const double virtual_s = clock.now_s() - t0;
  state.SetItemsProcessed(n);
  state.counters["virtual_Hz"] = static_cast<double>(n) / virtual_s;
  state.counters["chip_max_Hz"] = driver->max_rate_hz();
  state.counters["of_chip_max"] = static_cast<double>(n) / virtual_s / driver->max_rate_hz();
  state.counters["reports_per_sample"] =
      static_cast<double>(bench.bus().reports_exchanged() - reports0) / static_cast<double>(n);
}

// Both chips on one bridge, interleaved with the split-phase calls as the campaign runner does: samples of
// each per Clock second.
void both_bench(benchmark::State& state, double round_trip_s) {
  VirtualClock clock;
  sim::SensorSimConfig config;
  config.mcp2221.report_round_trip_s = round_trip_s;
  sim::SimBench bench(config, clock, sim::fixed_field({20, -5, 40}));
  Rm3100Driver rm(bench.bus(), clock);
  Mmc5983Settings pairs;
  pairs.set_reset = true;
  Mmc5983Driver mmc(bench.bus(), clock, pairs);
  rm.initialise();
  mmc.initialise();
  std::int64_t n_rm = 0, n_mmc = 0;
  const double t0 = clock.now_s();
  rm.start_measurement();
  mmc.start_measurement();
  for (auto _ : state) {
    if (rm.data_ready()) {
      benchmark::DoNotOptimize(rm.read_result());
      ++n_rm;
      rm.start_measurement();
    }
    if (mmc.data_ready()) {
      benchmark::DoNotOptimize(mmc.read_result());
      ++n_mmc;
      mmc.start_measurement();
    }
    clock.sleep_s(std::max(0.0, std::min(rm.next_poll_time_s(), mmc.next_poll_time_s()) - clock.now_s()));
  }
  const double virtual_s = clock.now_s() - t0;
  state.SetItemsProcessed(n_rm + n_mmc);
  state.counters["rm3100_Hz"] = static_cast<double>(n_rm) / virtual_s;
  state.counters["rm3100_of_max"] = static_cast<double>(n_rm) / virtual_s / rm.max_rate_hz();
  state.counters["mmc5983_Hz"] = static_cast<double>(n_mmc) / virtual_s;
  state.counters["mmc5983_of_max"] = static_cast<double>(n_mmc) / virtual_s / mmc.max_rate_hz();
}

void register_all() {
  struct Case {
    std::string name;
    DriverFactory make;
  };
  std::vector<Case> cases;
  for (std::uint16_t cc : {std::uint16_t{50}, std::uint16_t{200}, std::uint16_t{400}}) {
    cases.push_back({fmt::format("rm3100/cc{}/single", cc), [cc](I2cBus& bus, Clock& clock) {
                       Rm3100Settings s;
                       s.cycle_count = {cc, cc, cc};
                       return std::make_unique<Rm3100Driver>(bus, clock, s);
                     }});
  }
  cases.push_back({"rm3100/cc200/continuous_tmrc92", [](I2cBus& bus, Clock& clock) {
                     Rm3100Settings s;
                     s.continuous = true;
                     s.tmrc = 0x92;
                     return std::make_unique<Rm3100Driver>(bus, clock, s);
                   }});
  for (int bw : {100, 800}) {
    cases.push_back({fmt::format("mmc5983/bw{}/one_shot", bw), [bw](I2cBus& bus, Clock& clock) {
                       Mmc5983Settings s;
                       s.bandwidth_hz = bw;
                       return std::make_unique<Mmc5983Driver>(bus, clock, s);
                     }});
  }
  cases.push_back({"mmc5983/bw100/set_reset", [](I2cBus& bus, Clock& clock) {
                     Mmc5983Settings s;
                     s.set_reset = true;
                     return std::make_unique<Mmc5983Driver>(bus, clock, s);
                   }});
  cases.push_back({"mmc5983/bw800/continuous_1000Hz", [](I2cBus& bus, Clock& clock) {
                     Mmc5983Settings s;
                     s.bandwidth_hz = 800;
                     s.continuous_frequency_hz = 1000;
                     return std::make_unique<Mmc5983Driver>(bus, clock, s);
                   }});
  for (const auto& c : cases) {
    for (int rt_ms : {0, 1}) {
      benchmark::RegisterBenchmark(
          fmt::format("BM_Read/{}/usb_rt_ms:{}", c.name, rt_ms).c_str(),
          [make = c.make, rt_ms](benchmark::State& s) { read_bench(s, make, rt_ms * 1e-3); });
    }
  }
  for (int rt_ms : {0, 1})
    benchmark::RegisterBenchmark(fmt::format("BM_BothChipsOneBridge/usb_rt_ms:{}", rt_ms).c_str(),
                                 [rt_ms](benchmark::State& s) { both_bench(s, rt_ms * 1e-3); });
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
