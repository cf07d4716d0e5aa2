// SPDX-License-Identifier: MIT
// `harness run|report|export` against hostile directories, scenarios and stores (issue 15): a non-empty
// --out, a chip asked for more than its rate, read-only, truncated and page-corrupted stores, a full disk.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <sys/stat.h>
#include <unistd.h>

#include "common/file_text.hpp"
#include "run_process.hpp"
#include "store/run_store.hpp"

using namespace hh;
using Catch::Matchers::Contains;
using hh::test::run_harness;
using hh::test::run_process;
using hh::test::TempDir;
namespace fs = std::filesystem;

namespace {

std::string source(const std::string& rel) { return std::string(HARNESS_SOURCE_DIR) + "/" + rel; }

// A short run: 12 set points in virtual time.
std::string short_scenario(const std::string& extra_campaign = "", const std::string& rm3100 = "") {
  return "[campaign]\nname = \"short\"\ncage = \"" + source("cage/examples/sim.toml") + "\"\nsample_rate_Hz = 10\n" +
         extra_campaign + "[campaign.defaults]\nsettle_s = 0.2\ndwell_s = 0.5\n[campaign.sensors.rm3100]\n" + rm3100 +
         "[[step]]\nkind = \"sphere_sweep\"\ndirections = 12\nmagnitude_uT = 40\n";
}

// A finished short run in DIR/run.
std::string finished_run(const TempDir& dir) {
  const std::string run = dir.path() + "/run";
  const auto r = run_harness({"run", dir.write("s.toml", short_scenario()), "--sim", "--out", run, "--quiet"});
  INFO(r.err);
  REQUIRE((r.exit_code == 0 || r.exit_code == 5));
  return run;
}

std::string bytes_of(const std::string& file) { return hh::read_text_file(file, "file", 1u << 30); }

}  // namespace

TEST_CASE("run --out refuses a non-empty directory that is not a run, before anything is built",
          "[runner][cli][hostile]") {
  TempDir dir;
  const std::string out = dir.path() + "/results";
  fs::create_directories(out);
  const std::string mine = dir.write("results/report.html", "someone's report");
  const auto r = run_harness({"run", dir.write("s.toml", short_scenario()), "--sim", "--out", out, "--quiet"});
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains(out + ": not empty and not a run directory"));
  CHECK(bytes_of(mine) == "someone's report");
  CHECK(!fs::exists(out + "/run.sqlite"));
  // A file where the directory should be is refused too.
  const std::string file = dir.write("plain", "x");
  CHECK(run_harness({"run", dir.path() + "/s.toml", "--sim", "--out", file, "--quiet"}).exit_code == 2);
  // An empty directory is fine.
  fs::create_directories(dir.path() + "/empty");
  CHECK(run_harness({"run", dir.path() + "/s.toml", "--sim", "--out", dir.path() + "/empty", "--quiet"}).exit_code ==
        0);
}

TEST_CASE("a run.sqlite that is a directory is refused (exit 2, naming it) by report, export, --resume and --out",
          "[runner][cli][hostile]") {
  // Issue 24: SQLite's "disk I/O error" for it was an exit 1, as if the disk had failed.
  TempDir dir;
  const std::string run = dir.path() + "/run";
  fs::create_directories(run + "/run.sqlite");
  const std::string scenario = dir.write("s.toml", short_scenario());
  for (const std::vector<std::string>& args : {std::vector<std::string>{"report", run},
                                               {"export", run, "--csv", dir.path() + "/csv"},
                                               {"run", "--resume", run},
                                               {"run", scenario, "--sim", "--out", run, "--quiet"}}) {
    const auto r = run_harness(args);
    INFO(args[0] << " " << args[1] << ": " << r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Contains(run + "/run.sqlite: is a directory, not a run store"));
  }
  CHECK(fs::is_directory(run + "/run.sqlite"));  // left as it was
  CHECK(!fs::exists(dir.path() + "/csv"));
}

TEST_CASE("run --out DIR holding a run of the same scenario resumes it; another scenario's run is left alone",
          "[runner][cli][hostile]") {
  // Issue 15: every non-empty DIR was refused, so the command that was interrupted could not simply be given
  // again. The store's scenario hash (with the cage, mode, seed and simulation) decides.
  TempDir dir;
  const std::string scenario = dir.write("s.toml", short_scenario());
  // The RM3100 saturates 3 s into the campaign: --stop-on-sensor-fault ends the run there, interrupted.
  const std::string magnet = dir.write("magnet.toml", "[rm3100]\nfault = \"saturation\"\nfault_after_s = 3\n");
  const std::string run = dir.path() + "/run";
  const std::vector<std::string> command{"run", scenario, "--sim", "--sim-config", magnet, "--out", run, "--quiet"};
  std::vector<std::string> stopping = command;
  stopping.push_back("--stop-on-sensor-fault");
  const auto first = run_harness(stopping);
  INFO(first.err);
  REQUIRE(first.exit_code == 4);
  const int committed = store::RunStore::open(run, true).committed_setpoints();
  REQUIRE(committed > 0);
  REQUIRE(committed < 12);

  // Another scenario, another seed, another simulation: refused, exit 2, the run not written to.
  const std::string other = dir.write("other.toml", short_scenario("", "cycle_count = 100\n"));
  const std::string before = bytes_of(run + "/run.sqlite");
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"run", other, "--sim", "--sim-config", magnet, "--out", run, "--quiet"},
           {"run", scenario, "--sim", "--sim-config", magnet, "--out", run, "--quiet", "--seed", "7"},
           {"run", scenario, "--sim", "--out", run, "--quiet"}}) {
    const auto r = run_harness(args);
    INFO(args[1] << " " << r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Contains(run + ": already holds a run, and ") && Contains("it is left as it is"));
  }
  CHECK(bytes_of(run + "/run.sqlite") == before);
  CHECK(store::RunStore::open(run, true).meta("status") == "interrupted");

  // The same command again: resumed after the last committed set point, to the end.
  const auto again = run_harness(command);
  INFO(again.err);
  CHECK((again.exit_code == 0 || again.exit_code == 5));
  CHECK_THAT(again.err, Contains("already holds this run") && Contains("resumed after its last committed set point"));
  {
    const store::RunStore s = store::RunStore::open(run, true);
    CHECK(s.committed_setpoints() == 12);
    CHECK(s.meta("status") == "complete");
    CHECK(s.meta("sessions") == "2");
  }
  // Once more: complete, nothing is run again; the report is written from the record.
  const std::string complete = bytes_of(run + "/run.sqlite");
  const auto third = run_harness(command);
  INFO(third.err);
  CHECK((third.exit_code == 0 || third.exit_code == 5));
  CHECK_THAT(third.err, Contains("complete, nothing run again"));
  CHECK_THAT(third.out, Contains("report: " + run + "/report.html"));
  CHECK(bytes_of(run + "/run.sqlite") == complete);
}

TEST_CASE("run refuses a sample rate above the chip's maximum, as sensors read does, says how long it plans",
          "[runner][cli][hostile]") {
  TempDir dir;
  // RM3100 at cycle count 400: about 1.6e2 Hz for the three axes; 5000 Hz is beyond it.
  const std::string fast = short_scenario("", "cycle_count = 400\n");
  std::string text = fast;
  text.replace(text.find("sample_rate_Hz = 10"), 19, "sample_rate_Hz = 5000");
  text.replace(text.find("dwell_s = 0.5"), 13, "dwell_s = 0.01");
  const auto r = run_harness({"run", dir.write("fast.toml", text), "--sim", "--out", dir.path() + "/r"});
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("sample_rate_Hz = 5000 exceeds the rm3100's maximum of"));
  CHECK(!fs::exists(dir.path() + "/r/run.sqlite"));
  // Without --quiet the planned duration is printed before the run starts.
  const auto ok = run_harness({"run", dir.write("s.toml", short_scenario()), "--sim", "--out", dir.path() + "/ok"});
  CHECK_THAT(ok.err, Contains("harness run: 12 set points, planned 0.1 min of settle and dwell"));
}

TEST_CASE("report and export open the store read-only: a run archived read-only is still read",
          "[runner][cli][hostile]") {
  TempDir dir;
  const std::string run = finished_run(dir);
  const std::string db = run + "/run.sqlite";
  const std::string before = bytes_of(db);
  ::chmod(db.c_str(), 0444);
  ::chmod(run.c_str(), 0555);
  // As root the permissions above do not bind (CAP_DAC_OVERRIDE), and a store opened for writing would be read all
  // the same: the commands then run without that capability (setpriv, util-linux), still as root, so a checkout
  // under a 0700 /root stays reachable, but the modes bind.
  std::vector<std::string> as_reader;
  if (::geteuid() == 0)
    as_reader = {"/usr/bin/setpriv", "--inh-caps=-dac_override,-dac_read_search",
                 "--bounding-set=-dac_override,-dac_read_search", "--"};
  auto reader = [&](std::vector<std::string> args) {
    std::vector<std::string> argv = as_reader;
    argv.push_back(HARNESS_BIN_PATH);
    argv.insert(argv.end(), args.begin(), args.end());
    return run_process(argv);
  };
  const std::string csv = dir.path() + "/out/csv";
  const auto e = reader({"export", run, "--csv", csv});
  INFO(e.err);
  CHECK(e.exit_code == 0);
  CHECK(fs::exists(csv + "/samples.csv"));
  const auto read_only_report = reader({"report", run});
  INFO(read_only_report.err);
  // The store is read; only the report cannot be written into the read-only directory.
  CHECK_THAT(read_only_report.err, Contains("results.json.tmp: cannot write") && !Contains("run.sqlite"));
  ::chmod(run.c_str(), 0755);
  ::chmod(db.c_str(), 0644);
  // Read-only means not written at all (as root the permissions above do not bind; this does).
  CHECK(bytes_of(db) == before);
  const auto rep = run_harness({"report", run});
  CHECK((rep.exit_code == 0 || rep.exit_code == 5));
  CHECK(bytes_of(db) == before);
}

TEST_CASE(
    "a truncated store is malformed (exit 2); a page-corrupted one exits 2 with SQLite's message and no "
    "partial export",
    "[runner][cli][hostile]") {
  TempDir dir;
  const std::string run = finished_run(dir);
  const std::string db = run + "/run.sqlite";
  const std::string good = bytes_of(db);
  REQUIRE(good.size() > 8192);

  // Page-corrupt: overwrite the pages after the first with junk (the header stays valid).
  std::string corrupt = good;
  for (std::size_t i = 4096; i < corrupt.size(); ++i) corrupt[i] = static_cast<char>((i * 131) & 0xff);
  { std::ofstream(db, std::ios::binary | std::ios::trunc) << corrupt; }
  const std::string csv = dir.path() + "/csv";
  const auto e = run_harness({"export", run, "--csv", csv});
  CHECK(e.exit_code == 2);
  CHECK_THAT(e.err, Contains("malformed") || Contains("not a database"));
  CHECK(!fs::exists(csv));  // nothing half-written
  CHECK(run_harness({"report", run}).exit_code == 2);

  // Truncated: the first 100 bytes only.
  { std::ofstream(db, std::ios::binary | std::ios::trunc) << good.substr(0, 100); }
  const auto t = run_harness({"report", run});
  CHECK(t.exit_code == 2);
  CHECK_THAT(t.err, Contains("run.sqlite is malformed"));
  CHECK(run_harness({"run", "--resume", run}).exit_code == 2);
}

TEST_CASE("a full disk ends the run failed, recorded, cage de-energised, with the resume command",
          "[runner][cli][hostile]") {
  TempDir dir;
  const std::string scenario = dir.write("s.toml", short_scenario());
  // A file-size limit stands in for a full disk (no root, no loop device needed): SQLite's writes past it fail
  // (EFBIG), as past a full disk (ENOSPC). The harness ignores SIGXFSZ, so the write fails instead of killing
  // the process. Where in the run the limit bites depends on the sizes of the metadata; so every limit from
  // 4 KiB up is tried: each must end cleanly, one must end while the start of the run is recorded (issue 15:
  // that ended "harness: error: ..." with a half-written run.sqlite that could be neither resumed nor
  // reported) and one inside the campaign.
  bool at_start = false, mid_run = false;
  for (int kib = 4; kib <= 4096 && !mid_run; kib = std::max(kib + 1, kib * 5 / 4)) {
    INFO("ulimit -f " << kib << " KiB");
    const std::string run = dir.path() + "/run" + std::to_string(kib);
    const auto r = run_process({"/bin/sh", "-c", "ulimit -f " + std::to_string(kib * 2) + "; exec \"$0\" \"$@\"",
                                HARNESS_BIN_PATH, "run", scenario, "--sim", "--out", run, "--quiet"});
    INFO(r.err);
    REQUIRE((r.exit_code == 0 || r.exit_code == 1));  // never a signal (SIGXFSZ is 153), never a crash
    if (r.exit_code == 0) break;                      // the limit is above what the run needs
    REQUIRE_THAT(r.err, Contains("harness run: cannot record the run:") && Contains("the cage is de-energised"));
    if (r.err.find("nothing was recorded") != std::string::npos) {
      // Before the first set point: no half-written store is left behind, and the directory this run
      // created is gone again, so the same command can be given again once there is space.
      at_start = true;
      CHECK_THAT(r.err, Contains("nothing was recorded (" + run + " removed again): free space, then run it again"));
      CHECK(!fs::exists(run));
      continue;
    }
    mid_run = true;
    CHECK_THAT(r.err, Contains("the cage is de-energised") && Contains("resume with: harness run --resume " + run));
    // The log emptied into the database, the status fits again: the run is marked failed, with the reason.
    CHECK_THAT(r.err, Contains("the run is marked failed"));
    const int committed = [&] {
      const store::RunStore s = store::RunStore::open(run, true);
      CHECK(s.meta("status") == "failed");
      const auto events = s.events();
      CHECK(std::any_of(events.begin(), events.end(), [](const store::EventRecord& e) {
        return e.source == "runner" && e.message.find("run failed: run store:") == 0;
      }));
      return s.committed_setpoints();
    }();
    CHECK(committed < 12);
    // Space again: the run resumes after its last committed set point and completes.
    const auto resumed = run_harness({"run", "--resume", run, "--quiet"});
    INFO(resumed.err);
    CHECK(resumed.exit_code == 0);
    CHECK(store::RunStore::open(run, true).committed_setpoints() == 12);
  }
  CHECK(at_start);
  CHECK(mid_run);
}

TEST_CASE("a full disk while a resumed run's start is recorded keeps the run and prints the resume command",
          "[runner][cli][hostile]") {
  TempDir dir;
  const std::string magnet = dir.write("magnet.toml", "[rm3100]\nfault = \"saturation\"\nfault_after_s = 3\n");
  const std::string run = dir.path() + "/run";
  const auto first = run_harness({"run", dir.write("s.toml", short_scenario()), "--sim", "--sim-config", magnet,
                                  "--out", run, "--quiet", "--stop-on-sensor-fault"});
  REQUIRE(first.exit_code == 4);
  // Limits from the WAL index's 32 KiB up: the first ones bite while "running", the session count and the
  // start events are written (each a commit to the write-ahead log), before any set point.
  bool at_start = false;
  for (int kib = 33; kib <= 256 && !at_start; ++kib) {
    INFO("ulimit -f " << kib << " KiB");
    const int committed = store::RunStore::open(run, true).committed_setpoints();
    const auto r = run_process({"/bin/sh", "-c", "ulimit -f " + std::to_string(kib * 2) + "; exec \"$0\" \"$@\"",
                                HARNESS_BIN_PATH, "run", "--resume", run, "--quiet"});
    INFO(r.err);
    REQUIRE((r.exit_code == 0 || r.exit_code == 1 || r.exit_code == 5));
    if (r.exit_code != 1) break;
    if (r.err.find("nothing new was recorded") == std::string::npos) continue;
    at_start = true;
    CHECK_THAT(r.err, Contains("the cage is de-energised") && Contains("every committed set point is kept") &&
                          Contains("resume with: harness run --resume " + run));
    const store::RunStore s = store::RunStore::open(run, true);
    CHECK(s.committed_setpoints() == committed);
    CHECK(s.meta("status") != "running");
  }
  CHECK(at_start);
}

TEST_CASE("a sensor that stops answering mid-run: exit 4, run failed, the fault recorded at its set point",
          "[runner][cli][fault]") {
  TempDir dir;
  const std::string run = dir.path() + "/run";
  // The RM3100 stops acknowledging 3 s into the campaign (virtual time): a few set points are committed first.
  const std::string sim = dir.write("sim.toml", "[rm3100]\nfault = \"nack\"\nfault_after_s = 3\n");
  const auto r = run_harness(
      {"run", dir.write("s.toml", short_scenario()), "--sim", "--sim-config", sim, "--out", run, "--quiet"});
  INFO(r.err);
  CHECK(r.exit_code == 4);
  CHECK_THAT(r.err, Contains("hardware failure") && Contains("the cage is de-energised") &&
                        Contains("resume with: harness run --resume " + run));
  const store::RunStore s = store::RunStore::open(run, true);
  CHECK(s.meta("status") == "failed");
  const int at = s.committed_setpoints();
  CHECK(at > 0);
  CHECK(at < 12);
  bool recorded = false;
  for (const auto& e : s.events())
    if (e.source == "runner" && e.message.find("run failed: ") == 0) {
      recorded = true;
      CHECK(e.setpoint == at);
    }
  CHECK(recorded);
}
