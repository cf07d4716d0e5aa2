// The driver against the simulated cage over real Modbus traffic (loopback TCP and a pty pair), in virtual time.
#include <cmath>

#include <catch2/catch.hpp>

#include "tests/cage/sim_fixture.hpp"

using namespace hh::cage;
using hh::VirtualClock;

TEST_CASE("apply_field over loopback TCP reaches the commanded field and de-energises", "[cage][sim][tcp]") {
  VirtualClock clock(1000.0);
  const CageConfig config = test::example_config();
  sim::SimulatedCage sim(config, test::exact_parameters(), clock);
  test::EventLog log;
  {
    Cage cage(sim.client_config(config), clock, log.sink());
    CHECK(cage.identities()[0].model == "Riden RD6006 (id 60062)");
    const Eigen::Vector3d b(20.0, -35.0, 42.0);
    const FieldResult r = cage.apply_field(b);
    const Eigen::Vector3d truth = sim.true_field_uT(clock.now_s());
    // The true field matches the model's prediction for the quantised currents exactly (the exact simulation)...
    CHECK((truth - r.predicted_field_uT).norm() < 1e-6);
    // ...and the commanded field within the RD6006's 1 mA step (≈ 0.05 µT per axis).
    CHECK((truth - b).cwiseAbs().maxCoeff() < 0.05 * 0.55);
    for (int k = 0; k < 3; ++k) CHECK(std::abs(r.readback_currents_A(k) - r.currents_A(k)) <= 0.004);
    CHECK(r.settle_time_s > 0);
    CHECK(r.settled_s - r.commanded_s >= config.limits.settle_hold_s);
    CHECK(sim.stats().physics.hot_switches == 0);
  }
  CHECK(test::all_off(sim));
  CHECK(sim.stats().physics.both_pairs_closed == 0);
}
