// SPDX-License-Identifier: MIT
// `harness run` and `harness report` when their output goes away (issue 24): a reader that exits mid-run
// (`2>&1 | head -1`), a pipe whose reader is gone before the first write, a descriptor closed at start
// (`2>&-`), and a terminal that hangs up (ssh dropped: SIGHUP, then every write to it fails with EIO). A
// diagnostic that cannot be written is dropped; the campaign, its safe stop and its record go on. Before the fix
// fmt::print threw on the failed write, main's handler threw again while printing it, and the process ended in
// SIGABRT (134) with the run left `running`.
#include <algorithm>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>
#include <poll.h>
#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include "run_process.hpp"
#include "store/run_store.hpp"

using namespace hh;
using Catch::Matchers::Contains;
using hh::test::BackgroundProcess;
using hh::test::run_harness;
using hh::test::TempDir;
namespace fs = std::filesystem;

namespace {

std::string source(const std::string& rel) { return std::string(HARNESS_SOURCE_DIR) + "/" + rel; }

// A campaign of a few seconds in real time (--realtime): 8 set points along one direction (no polarity switch
// after the first), a progress line after each.
std::string realtime_scenario() {
  return "[campaign]\nname = \"lost-output\"\ncage = \"" + source("cage/examples/sim.toml") +
         "\"\nsample_rate_Hz = 10\n[campaign.defaults]\nsettle_s = 0.1\ndwell_s = 0.3\n[campaign.sensors.rm3100]\n"
         "[[step]]\nkind = \"magnitude_steps\"\ndirection = [1, 1, 1]\nmagnitudes_uT = [40, 45, 50, 55, 60, 65, 70, "
         "75]\n";
}

bool has_event(const std::vector<store::EventRecord>& events, const std::string& source, const std::string& text) {
  return std::any_of(events.begin(), events.end(), [&](const store::EventRecord& e) {
    return e.source == source && e.message.find(text) != std::string::npos;
  });
}

// The last event of the cage: how the coils were left.
std::string last_cage_event(const std::vector<store::EventRecord>& events) {
  std::string last;
  for (const auto& e : events)
    if (e.source == "cage:cage") last = e.message;
  return last;
}

// A program on a pseudo-terminal that is its controlling terminal (a login shell's child, an ssh session).
struct OnTerminal {
  int master = -1;
  pid_t pid = -1;
  std::string seen;
  explicit OnTerminal(const std::vector<std::string>& argv) {
    pid = ::forkpty(&master, nullptr, nullptr, nullptr);
    REQUIRE(pid >= 0);
    if (pid == 0) {
      std::signal(SIGPIPE, SIG_DFL);
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      ::execv(args[0], args.data());
      ::_exit(127);
    }
  }
  ~OnTerminal() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
    if (master >= 0) ::close(master);
  }
  bool wait_for(const std::string& text, double timeout_s) {
    const auto end =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s * test::time_factor());
    char buffer[4096];
    while (seen.find(text) == std::string::npos) {
      if (std::chrono::steady_clock::now() > end) return false;
      pollfd p{master, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      const ssize_t n = ::read(master, buffer, sizeof buffer);
      if (n <= 0) return false;
      seen.append(buffer, static_cast<std::size_t>(n));
    }
    return true;
  }
  // The terminal goes away: the kernel hangs the session up (SIGHUP to its leader), and every later write to the
  // terminal fails with EIO.
  void hang_up() {
    ::close(master);
    master = -1;
  }
  int finish(double timeout_s) {
    const auto end =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s * test::time_factor());
    int status = 0;
    while (::waitpid(pid, &status, WNOHANG) != pid) {
      if (std::chrono::steady_clock::now() > end) {
        ::kill(pid, SIGKILL);
        ::waitpid(pid, &status, 0);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    pid = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
};

}  // namespace

TEST_CASE("a run whose reader goes away mid-campaign carries on: complete, recorded, reported, coils off",
          "[runner][cli][lost-output]") {
  TempDir dir;
  const std::string run = dir.path() + "/run";
  BackgroundProcess p(
      {HARNESS_BIN_PATH, "run", dir.write("s.toml", realtime_scenario()), "--sim", "--realtime", "--out", run});
  REQUIRE(p.wait_for_error("set point 1/8"));
  p.close_output();  // `2>&1 | head -1`: head has gone; the next progress line fails with EPIPE
  const auto r = p.finish(60);
  CHECK(r.term_signal == 0);
  CHECK((r.exit_code == 0 || r.exit_code == 5));  // the campaign's own verdict
  const store::RunStore s = store::RunStore::open(run);
  CHECK(s.meta("status") == "complete");
  CHECK(s.committed_setpoints() == 8);
  const auto events = s.events();
  CHECK_THAT(last_cage_event(events), Contains("outputs off, relays open"));
  CHECK(fs::exists(run + "/results.json"));
  CHECK(fs::exists(run + "/report.html"));
}

TEST_CASE(
    "a run stopped after its output went away: safe stop, interrupted with its event, the resume command "
    "where it can be printed",
    "[runner][cli][lost-output]") {
  TempDir dir;
  const std::string scenario = dir.write("s.toml", realtime_scenario());
  SECTION("stdout and stderr gone: exit 130, the record says it all") {
    const std::string run = dir.path() + "/run";
    BackgroundProcess p({HARNESS_BIN_PATH, "run", scenario, "--sim", "--realtime", "--out", run});
    REQUIRE(p.wait_for_error("set point 2/8"));
    p.close_output();
    std::this_thread::sleep_for(std::chrono::milliseconds(800));  // at least one more (failed) progress line
    p.signal(SIGINT);
    const auto r = p.finish(60);
    CHECK(r.term_signal == 0);
    CHECK(r.exit_code == 130);
    const store::RunStore s = store::RunStore::open(run);
    CHECK(s.meta("status") == "interrupted");
    const auto events = s.events();
    CHECK(has_event(events, "runner", "interrupted by signal 2"));
    CHECK_THAT(last_cage_event(events), Contains("outputs off, relays open"));
  }
  SECTION("stderr gone, stdout still read: the resume command comes on stdout") {
    const std::string run = dir.path() + "/run2";
    // bash: stderr into a pipe whose reader exits at once; stdout stays ours.
    BackgroundProcess p({"/bin/bash", "-c",
                         "exec '" + std::string(HARNESS_BIN_PATH) + "' run '" + scenario +
                             "' --sim --realtime --out '" + run + "' 2> >(head -c 1 >/dev/null)"});
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    p.signal(SIGINT);
    const auto r = p.finish(60);
    CHECK(r.exit_code == 130);
    CHECK_THAT(r.out, Contains("interrupted by signal 2") && Contains("harness run --resume " + run));
    CHECK(store::RunStore::open(run).meta("status") == "interrupted");
  }
}

TEST_CASE("a run with stderr closed at start (2>&-) does not write into its own store",
          "[runner][cli][lost-output]") {
  TempDir dir;
  const std::string run = dir.path() + "/run";
  // Descriptor 2 closed: the first file the harness opens would take it, and every diagnostic would go there.
  const auto r =
      test::run_process({"/bin/bash", "-c",
                         "exec '" + std::string(HARNESS_BIN_PATH) + "' run '" +
                             dir.write("s.toml", realtime_scenario()) + "' --sim --out '" + run + "' 2>&-"});
  INFO(r.out);
  CHECK((r.exit_code == 0 || r.exit_code == 5));
  const store::RunStore s = store::RunStore::open(run);
  CHECK(s.meta("status") == "complete");
  CHECK(s.committed_setpoints() == 8);
  CHECK(fs::exists(run + "/report.html"));
}

TEST_CASE("a run whose terminal hangs up (SIGHUP, then EIO on every write) stops safely: 129, interrupted",
          "[runner][cli][lost-output]") {
  TempDir dir;
  const std::string run = dir.path() + "/run";
  OnTerminal t(
      {HARNESS_BIN_PATH, "run", dir.write("s.toml", realtime_scenario()), "--sim", "--realtime", "--out", run});
  REQUIRE(t.wait_for("set point 2/8", 30));
  t.hang_up();
  CHECK(t.finish(60) == 128 + SIGHUP);
  const store::RunStore s = store::RunStore::open(run);
  CHECK(s.meta("status") == "interrupted");
  const auto events = s.events();
  CHECK(has_event(events, "runner", "interrupted by signal 1"));
  CHECK_THAT(last_cage_event(events), Contains("outputs off, relays open"));
}

TEST_CASE("report and export whose reader has gone exit with their own code, not 141", "[runner][cli][lost-output]") {
  TempDir dir;
  const std::string run = dir.path() + "/run";
  const auto made = run_harness({"run", dir.write("s.toml", realtime_scenario()), "--sim", "--out", run, "--quiet"});
  REQUIRE((made.exit_code == 0 || made.exit_code == 5));
  fs::remove(run + "/report.html");
  // `harness report DIR | head -0`: stdout's reader gone before the first line.
  const auto report = test::run_with_dead_output({HARNESS_BIN_PATH, "report", run});
  INFO(report.err);
  CHECK(report.term_signal == 0);
  CHECK(report.exit_code == made.exit_code);  // the verdict's code: the report is written
  CHECK(fs::exists(run + "/report.html"));
  const auto both = test::run_with_dead_output({HARNESS_BIN_PATH, "report", run}, true);
  CHECK(both.exit_code == made.exit_code);
  const auto exported = test::run_with_dead_output({HARNESS_BIN_PATH, "export", run, "--csv", dir.path() + "/csv"});
  CHECK(exported.exit_code == 0);
  CHECK(fs::exists(dir.path() + "/csv/samples.csv"));
  // A command whose product is standard output itself did not deliver it: 1, said on stderr.
  const auto json = test::run_with_dead_output(
      {HARNESS_BIN_PATH, "field", "--lat", "-34.92", "--lon", "-57.95", "--time", "2025-08-01", "--json"});
  CHECK(json.term_signal == 0);
  CHECK(json.exit_code == 1);
  CHECK_THAT(json.err, Contains("standard output"));
}
