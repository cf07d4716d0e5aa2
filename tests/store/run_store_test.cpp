// SPDX-License-Identifier: MIT
#include "store/run_store.hpp"

#include <filesystem>

#include <catch2/catch.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include "common/errors.hpp"
#include "run_process.hpp"
#include "store/sqlite_handle.hpp"

using namespace hh::store;
using hh::test::TempDir;

namespace {
SetpointRecord setpoint(int i) {
  SetpointRecord p;
  p.index = i;
  p.step_index = 1;
  p.step_kind = StepKind::sphere_sweep;
  p.role = i % 5 == 0 ? SetpointRole::holdout : SetpointRole::fit;
  p.commanded_uT = {10.0 * i, -2.5, 3.25};
  p.current_A = {0.1, -0.2, 0.3};
  p.orbit_t_s = i == 2 ? std::optional<double>(12.5) : std::nullopt;
  p.settle_s = 0.05;
  p.t_start_s = i;
  p.t_end_s = i + 0.5;
  p.utc = "2026-12-14T00:00:00.000Z";
  return p;
}
std::vector<SampleRecord> samples(int i) {
  std::vector<SampleRecord> out;
  for (int k = 0; k < 3; ++k) {
    SampleRecord s;
    s.setpoint = i;
    s.sensor = k == 2 ? hh::SensorKind::mmc5983 : hh::SensorKind::rm3100;
    s.t_s = i + 0.1 * k;
    s.raw_counts = {-8388608, 8388607, 131072 + k};
    s.field_uT = {1.5, -2.25, 1e-9};
    s.temperature_C = k == 2 ? std::optional<double>(24.5) : std::nullopt;
    s.flags = k == 1 ? hh::kSampleSaturated : 0u;
    out.push_back(s);
  }
  return out;
}
}  // namespace

TEST_CASE("a run store round-trips metadata, set points, samples, read-backs, events and truth", "[store]") {
  TempDir dir;
  {
    RunStore s = RunStore::create(dir.path(), false);
    s.set_meta("scenario_name", "smoke");
    s.set_meta("status", "running");
    s.set_meta("status", "complete");
    SimTruth truth;
    truth.sensors.emplace_back().name = "rm3100";
    s.set_truth(truth);
    for (int i = 0; i < 4; ++i) {
      ReadbackRecord r{i,   hh::Axis::x, i + 0.05, 0.1, 1.2, 1.19, 0.0999, hh::Regulation::cc, hh::Protection::none,
                       true};
      EventRecord e{i + 0.2, "2026-12-14T00:00:01.000Z", std::nullopt, hh::Severity::warning,
                    "cage",  "retry after timeout"};
      s.commit_setpoint(
          setpoint(i), samples(i), {r}, {e}, Vec3{1, 2, 3}, std::nullopt,
          {{hh::SensorKind::rm3100, Vec3{1.0 + i, 2, 3}}, {hh::SensorKind::mmc5983, Vec3{-1, -2, 0.5 * i}}});
    }
    s.add_event({9, "2026-12-14T00:00:09.000Z", std::nullopt, hh::Severity::info, "runner", "done"});
  }
  const RunStore s = RunStore::open(dir.path());
  CHECK(s.meta("status") == "complete");
  CHECK(s.meta("missing") == std::nullopt);
  CHECK(s.committed_setpoints() == 4);
  const auto sp = s.setpoints();
  REQUIRE(sp.size() == 4);
  CHECK(sp[3].commanded_uT == Vec3{30.0, -2.5, 3.25});
  CHECK(sp[2].orbit_t_s == 12.5);
  CHECK(!sp[1].orbit_t_s);
  CHECK(sp[0].role == SetpointRole::holdout);
  const auto rm = s.samples(hh::SensorKind::rm3100);
  REQUIRE(rm.size() == 8);
  CHECK(rm[0].raw_counts[0] == -8388608);
  CHECK(rm[1].flags == hh::kSampleSaturated);
  CHECK(rm[0].field_uT[2] == 1e-9);
  CHECK(s.samples(hh::SensorKind::mmc5983)[0].temperature_C == 24.5);
  CHECK(s.sensors() == std::vector<hh::SensorKind>{hh::SensorKind::mmc5983, hh::SensorKind::rm3100});
  CHECK(s.readbacks().size() == 4);
  CHECK(s.readbacks()[1].axis == hh::Axis::x);
  CHECK(s.readbacks()[1].mode == hh::Regulation::cc);
  CHECK(s.events().back().severity == hh::Severity::info);
  const auto ev = s.events();
  REQUIRE(ev.size() == 5);
  CHECK(ev[0].setpoint == 0);
  CHECK(!ev[4].setpoint);
  CHECK(s.true_fields().at(3) == Vec3{1, 2, 3});
  const auto seen = s.sensor_true_fields();  // each chip's own field
  REQUIRE(seen.size() == 2);
  CHECK(seen.at(hh::SensorKind::rm3100).at(2) == Vec3{3, 2, 3});
  CHECK(seen.at(hh::SensorKind::mmc5983).at(3) == Vec3{-1, -2, 1.5});
  CHECK(s.truth().count("sensor.rm3100") == 1);
}

TEST_CASE("a set point is committed whole or not at all", "[store]") {
  TempDir dir;
  RunStore s = RunStore::create(dir.path(), false);
  s.commit_setpoint(setpoint(0), samples(0), {}, {});
  // The same index again violates the primary key: nothing of the second attempt may remain.
  CHECK_THROWS(s.commit_setpoint(setpoint(0), samples(0), {}, {}));
  CHECK(s.committed_setpoints() == 1);
  CHECK(s.samples(hh::SensorKind::rm3100).size() == 2);
}

TEST_CASE("committed set points survive a SIGKILL of the writer", "[store]") {
  TempDir dir;
  const pid_t child = fork();
  if (child == 0) {
    RunStore s = RunStore::create(dir.path(), false);
    for (int i = 0; i < 3; ++i) s.commit_setpoint(setpoint(i), samples(i), {}, {});
    kill(getpid(), SIGKILL);
    _exit(0);
  }
  int status = 0;
  waitpid(child, &status, 0);
  REQUIRE(WIFSIGNALED(status));
  const RunStore s = RunStore::open(dir.path());
  CHECK(s.committed_setpoints() == 3);
  CHECK(s.samples(hh::SensorKind::rm3100).size() == 6);
}

TEST_CASE("opening something that is not a run store is refused with the directory named", "[store]") {
  TempDir dir;
  CHECK_THROWS_AS(RunStore::open(dir.path()), hh::InputError);
  RunStore::create(dir.path() + "/run", false);
  CHECK_THROWS_WITH(RunStore::create(dir.path() + "/run", false), Catch::Matchers::Contains("already holds a run"));
  std::filesystem::create_directory(dir.path() + "/other");
  dir.write("other/run.sqlite", "");
  CHECK_THROWS_WITH(RunStore::open(dir.path() + "/other"), Catch::Matchers::Contains("not a harness run store"));
}

TEST_CASE("a set point with a role this build does not know is refused with the row named", "[store]") {
  TempDir dir;
  {
    RunStore s = RunStore::create(dir.path(), false);
    s.commit_setpoint(setpoint(0), samples(0), {}, {});
  }
  {
    Database db(dir.path() + "/run.sqlite", Database::Mode::read_write);
    db.exec("UPDATE setpoints SET role = 'late'");
  }
  const RunStore s = RunStore::open(dir.path());
  CHECK_THROWS_WITH(s.setpoints(), Catch::Matchers::Contains("setpoints row 0: unknown role 'late'"));
}

TEST_CASE("reference readings round-trip, and a store recorded before their table still opens and resumes",
          "[store]") {
  TempDir dir;
  {
    RunStore s = RunStore::create(dir.path(), false);
    ReferenceRecord r;
    r.setpoint = 0;
    r.t_s = 0.75;
    r.magnitude_uT = 41.234567;
    r.sigma_uT = 2e-5;
    r.readings = 3;
    r.scatter_uT = 3e-5;
    s.commit_setpoint(setpoint(0), samples(0), {}, {}, std::nullopt, r);
    s.commit_setpoint(setpoint(1), samples(1), {}, {});  // a set point without a reading
  }
  {
    const RunStore s = RunStore::open(dir.path());
    const auto readings = s.reference_readings();
    REQUIRE(readings.size() == 1);
    const ReferenceRecord& r = readings.at(0);
    CHECK(r.t_s == 0.75);
    CHECK(r.magnitude_uT == 41.234567);
    CHECK(r.sigma_uT == 2e-5);
    CHECK(r.readings == 3);
    CHECK(r.scatter_uT == 3e-5);
  }
  // As a run recorded by an earlier build: no reference_readings table.
  {
    Database db(dir.path() + "/run.sqlite", Database::Mode::read_write);
    db.exec("DROP TABLE reference_readings");
  }
  RunStore s = RunStore::open(dir.path());
  CHECK(s.reference_readings().empty());
  ReferenceRecord r;
  r.setpoint = 2;
  r.magnitude_uT = 30;
  r.sigma_uT = 1e-4;
  r.readings = 1;
  s.commit_setpoint(setpoint(2), samples(2), {}, {}, std::nullopt, r);
  CHECK(s.reference_readings().size() == 1);
  CHECK_FALSE(s.reference_readings().at(2).scatter_uT);
}

TEST_CASE("a closed run is one file: no -wal or -shm after the writer or a reader, and a resume writes in WAL",
          "[store]") {
  TempDir tmp;
  const auto dir = std::filesystem::path(tmp.path()) / "run";
  namespace fs = std::filesystem;
  const auto only_the_store = [&] {
    for (const char* suffix : {"-wal", "-shm", "-journal"}) {
      INFO(suffix);
      CHECK_FALSE(fs::exists(dir / (std::string("run.sqlite") + suffix)));
    }
  };
  {
    RunStore s = RunStore::create(dir, false);
    s.commit_setpoint(setpoint(0), samples(0), {}, {});
    CHECK(fs::exists(dir / "run.sqlite-wal"));  // written in WAL while open
  }
  only_the_store();
  {
    const RunStore reader = RunStore::open(dir, true);
    CHECK(reader.committed_setpoints() == 1);
  }
  only_the_store();
  {
    RunStore resumed = RunStore::open(dir);
    resumed.commit_setpoint(setpoint(1), samples(1), {}, {});
    CHECK(fs::exists(dir / "run.sqlite-wal"));
    // A reader open while the writer closes: the file stays in WAL mode, and nothing is lost.
    const RunStore reader = RunStore::open(dir, true);
    resumed = RunStore::open(dir);  // the first writer closed by the assignment
    CHECK(reader.committed_setpoints() == 2);
  }
  only_the_store();
  CHECK(RunStore::open(dir, true).committed_setpoints() == 2);
  only_the_store();
}
