// SPDX-License-Identifier: MIT
// The campaign runner in-process against the simulated cage and sensors: safe stop on SIGINT, refusals
// before anything is energised.
#include <csignal>

#include <catch2/catch.hpp>

#include "common/errors.hpp"
#include "common/stop_signal.hpp"
#include "run_process.hpp"
#include "runner/campaign_runner.hpp"
#include "runner/rig.hpp"
#include "store/run_store.hpp"

using namespace hh;
using Catch::Matchers::Contains;
using hh::test::TempDir;

namespace {
// Set points that need current on every axis, both polarities, so that an interruption finds the coils
// energised.
std::string scenario(const std::string& steps) {
  return R"(
[campaign]
name = "t"
sample_rate_Hz = 10
[campaign.defaults]
settle_s = 0.3
dwell_s = 0.2
[campaign.sensors.rm3100]
[campaign.sensors.mmc5983]
set_reset = true
)" + steps;
}
const std::string kSweep = "[[step]]\nkind = \"sphere_sweep\"\ndirections = 40\nmagnitude_uT = 60\n";
}  // namespace

TEST_CASE("SIGINT mid-campaign: the coils end at zero with outputs off, the run is kept as interrupted", "[runner]") {
  TempDir dir;
  runner::RunRequest r;
  r.scenario_file = dir.write("s.toml", scenario(kSweep));
  r.sim = true;
  r.out_dir = dir.path() + "/run";
  r.progress = false;
  bool energised_before = false;
  double current_after = -1;
  bool output_after = true;
  r.observer.after_setpoint = [&](int committed, runner::Rig& rig) {
    if (committed == 7) {
      energised_before = rig.simulated_coil_currents_A().cwiseAbs().maxCoeff() > 0.5 && rig.simulated_output_on();
      stop_signal::request(SIGINT);  // as the signal handler would
    }
  };
  r.observer.before_teardown = [&](runner::Rig& rig) {
    current_after = rig.simulated_coil_currents_A().cwiseAbs().maxCoeff();
    output_after = rig.simulated_output_on();
  };
  const runner::RunOutcome o = runner::run_campaign(r);
  stop_signal::reset();
  CHECK(energised_before);
  CHECK(o.end == runner::RunEnd::signal);
  CHECK(o.status() == hh::store::RunStatus::interrupted);
  CHECK(o.signal == SIGINT);
  CHECK(o.setpoints_done == 7);
  CHECK(current_after < 1e-6);
  CHECK_FALSE(output_after);
  const store::RunStore s = store::RunStore::open(dir.path() + "/run");
  CHECK(s.meta("status") == "interrupted");
  CHECK(s.committed_setpoints() == 7);
  const auto events = s.events();
  CHECK_THAT(events.back().message, Contains("interrupted by signal 2 after 7 of 40 set points; cage de-energised"));
}

TEST_CASE("a set point beyond the cage's limits is refused before anything exists, naming step and axis",
          "[runner]") {
  TempDir dir;
  runner::RunRequest r;
  r.scenario_file =
      dir.write("s.toml", scenario("[[step]]\nkind = \"setpoints\"\nfields_uT = [[10, 0, 0], [0, 400, 0]]\n"));
  r.sim = true;
  r.out_dir = dir.path() + "/run";
  r.progress = false;
  CHECK_THROWS_WITH(runner::run_campaign(r), Contains("s.toml:12 (step 1, setpoints): set point 1 is outside the "
                                                      "cage's limits: set point [0.000, 400.000, 0.000] µT") &&
                                                 Contains("max_field_uT"));
  CHECK_FALSE(std::filesystem::exists(dir.path() + "/run"));
}

TEST_CASE("a sensor the simulation leaves off the bus is refused", "[runner]") {
  TempDir dir;
  runner::RunRequest r;
  r.scenario_file = dir.write("s.toml", scenario(kSweep));
  r.sim = true;
  r.sim_config = dir.write("sim.toml", "[mmc5983]\npresent = false\n");
  r.out_dir = dir.path() + "/run";
  r.progress = false;
  CHECK_THROWS_WITH(runner::run_campaign(r), Contains("reads the mmc5983 but the simulation config leaves it off"));
  CHECK_FALSE(std::filesystem::exists(dir.path() + "/run"));
  r.sim_config = dir.write("bad.toml", "[cage]\ncoil_matrix_error = 0.1\n");
  CHECK_THROWS_WITH(runner::run_campaign(r), Contains("bad.toml:2") && Contains("coil_matrix_error"));
}
