#include <catch2/catch.hpp>
#include <chrono>
#include <fmt/format.h>
#include "tests/cage/sim_fixture.hpp"
using namespace hh::cage;
TEST_CASE("dbg") {
  hh::VirtualClock clock(1000.0);
  CageConfig config = test::example_config();
  config.axes[2].profile = *builtin_profile("hm310p");
  config.axes[2].min_query_interval_s = 0.03;
  sim::ServeOptions so; so.tcp = false; so.rtu = true;
  sim::SimulatedCage sim(config, test::exact_parameters(), clock, so);
  fmt::print("rtu {} -> {}\n", sim.rtu_link(), sim.rtu_device());
  test::EventLog log;
  auto t0 = std::chrono::steady_clock::now();
  {
    Cage cage(sim.client_config(config, true), clock, log.sink());
    fmt::print("{} / {}\n", cage.identities()[0].model, cage.identities()[2].model);
    for (int i = 0; i < 10; ++i) {
      double a = i * 0.7;
      Eigen::Vector3d b(50*std::cos(a), 50*std::sin(a), 30*std::cos(1.3*a));
      auto r = cage.apply_field(b);
      fmt::print("settle {:.3f} s, sw {}, virt {:.2f}, err {:.4f} z {} {}\n", r.settle_time_s, r.polarity_switches, clock.now_s(), (sim.true_field_uT(clock.now_s()) - r.predicted_field_uT).norm(), r.axes[2].readback.current_out_A, to_string(r.axes[2].readback.regulation));
    }
    fmt::print("transactions {}\n", cage.bus_stats().transactions);
  }
  auto t1 = std::chrono::steady_clock::now();
  fmt::print("wall {:.3f} s\n", std::chrono::duration<double>(t1-t0).count());
  for (auto& e : log.events) if (e.kind != EventKind::info || e.message.find("safe") != std::string::npos) fmt::print("{:.3f} {} {} {}\n", e.time_s, to_string(e.kind), e.source, e.message);
  CHECK(test::all_off(sim));
}
