// SPDX-License-Identifier: MIT
// Live warnings of `harness run` (printed as they happen, above the progress bar), --stop-on-sensor-fault, and
// the record of routine events: the real binary against the simulator.
#include <algorithm>

#include <catch2/catch.hpp>

#include "run_process.hpp"
#include "store/run_store.hpp"

using namespace hh;
using Catch::Matchers::Contains;
using hh::test::run_harness;
using hh::test::TempDir;

namespace {

std::string source(const std::string& rel) { return std::string(HARNESS_SOURCE_DIR) + "/" + rel; }

// The RM3100 saturates from 20 s of virtual time on (a magnet brought near the sensor).
std::string saturating_sim_config(const TempDir& dir) {
  return dir.write("magnet.toml", "[rm3100]\nfault = \"saturation\"\nfault_after_s = 20\n");
}

}  // namespace

TEST_CASE("a saturated sensor is a live warning, the run goes on and the ambient checks are routine",
          "[runner][cli][warnings]") {
  TempDir dir;
  const std::string run = dir.path() + "/run";
  const auto r = run_harness({"run", source("scenarios/smoke.toml"), "--sim", "--sim-config",
                              saturating_sim_config(dir), "--out", run, "--quiet"});
  INFO(r.out << r.err);
  CHECK((r.exit_code == 0 || r.exit_code == 5));
  CHECK_THAT(r.err, Contains("warning: sensor rm3100: ") && Contains("flagged saturated"));
  const store::RunStore s = store::RunStore::open(run);
  CHECK(s.meta("status") == "complete");
  const auto events = s.events();
  // Every ambient check switched the coils off: recorded as that, never as a "safe stop".
  CHECK(std::none_of(events.begin(), events.end(), [](const store::EventRecord& e) {
    return e.message.find("safe stop (de-energise requested)") != std::string::npos;
  }));
  CHECK(std::any_of(events.begin(), events.end(), [](const store::EventRecord& e) {
    return e.message.find("coils off as requested") != std::string::npos;
  }));
  // In time order.
  CHECK(std::is_sorted(events.begin(), events.end(),
                       [](const store::EventRecord& a, const store::EventRecord& b) { return a.t_s < b.t_s; }));
}

TEST_CASE("a run with --stop-on-sensor-fault ends at the first flagged sample: interrupted, resumable, exit 4",
          "[runner][cli][warnings]") {
  TempDir dir;
  const std::string run = dir.path() + "/run";
  const auto r = run_harness({"run", source("scenarios/smoke.toml"), "--sim", "--sim-config",
                              saturating_sim_config(dir), "--out", run, "--quiet", "--stop-on-sensor-fault"});
  INFO(r.out << r.err);
  CHECK(r.exit_code == 4);
  CHECK_THAT(r.err, Contains("warning: sensor rm3100: ") && Contains("stopped at a sensor fault at set point") &&
                        Contains("resume with: harness run --resume"));
  const store::RunStore s = store::RunStore::open(run);
  CHECK(s.meta("status") == "interrupted");
  CHECK(s.committed_setpoints() > 0);
}
