// SPDX-License-Identifier: MIT
// The live view attached to real simulated campaigns, in-process: Pause holds the coils at zero (read from the
// simulated supplies), Abort is exactly the stop of SIGINT (interrupted, resumable), the feed sees every set
// point, and a browser that never reads or dies mid-stream costs the run nothing.
#include <chrono>
#include <csignal>
#include <map>
#include <thread>

#include <arpa/inet.h>
#include <catch2/catch.hpp>
#include <netinet/in.h>
#include <nlohmann/json.hpp>
#include <sys/socket.h>
#include <unistd.h>

#include "common/stop_signal.hpp"
#include "live/live_feed.hpp"
#include "live/live_publisher.hpp"
#include "live/live_server.hpp"
#include "run_process.hpp"
#include "runner/campaign_runner.hpp"
#include "runner/rig.hpp"
#include "store/run_store.hpp"
#include "store/vocabulary.hpp"

using namespace hh;
using namespace std::chrono_literals;
using Catch::Matchers::Contains;
using hh::test::TempDir;

namespace {

// 40 directions with hold-out points, so the running fit gets its points; every set point energises all axes.
std::string scenario(int directions) {
  return R"(
[campaign]
name = "live"
sample_rate_Hz = 10
holdout = 0.25
[campaign.defaults]
settle_s = 0.3
dwell_s = 0.3
[campaign.sensors.rm3100]
[campaign.sensors.mmc5983]
set_reset = true
[[step]]
kind = "sphere_sweep"
directions = )" +
         std::to_string(directions) +
         R"(
magnitude_uT = 50
)";
}

runner::RunRequest request(const TempDir& dir, const std::string& name, int directions = 40) {
  runner::RunRequest r;
  r.scenario_file = dir.write(name + ".toml", scenario(directions));
  r.sim = true;
  r.out_dir = dir.path() + "/" + name;
  r.progress = false;
  return r;
}

// A raw client of /events: a tiny receive window, so that the server's writes block once a few kB are unread.
int open_stream(const live::LiveServer& server) {
  const int port = server.port();
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  const int small = 2048;
  setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  REQUIRE(connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0);
  const std::string get = "GET /events?token=" + server.token() +
                          " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
                          "\r\nAccept: text/event-stream\r\n\r\n";
  REQUIRE(write(fd, get.data(), get.size()) == static_cast<ssize_t>(get.size()));
  return fd;
}

struct Timed {
  runner::RunOutcome outcome;
  double wall_s = 0;
};

Timed timed_run(const runner::RunRequest& r) {
  const auto t0 = std::chrono::steady_clock::now();
  Timed t{runner::run_campaign(r), 0};
  t.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return t;
}

}  // namespace

TEST_CASE("Pause finishes the set point, holds the coils at zero until Resume, and the run completes",
          "[live][runner]") {
  stop_signal::reset();
  TempDir dir;
  runner::RunRequest r = request(dir, "run");
  runner::RunControl control;
  r.control = &control;
  int committed_during_hold = -1, holds = 0, resumes = 0, last_committed = 0;
  double hold_current = -1;
  bool hold_output = true, energised_before = false;
  std::thread resumer;
  r.observer.after_setpoint = [&](int committed, runner::Rig& rig) {
    last_committed = committed;
    if (committed == 5) {
      energised_before = rig.simulated_coil_currents_A().cwiseAbs().maxCoeff() > 0.1 && rig.simulated_output_on();
      control.pause();
    }
  };
  r.observer.hold = [&](bool holding, int committed, runner::Rig& rig) {
    if (holding) {
      ++holds;
      committed_during_hold = committed;
      hold_current = rig.simulated_coil_currents_A().cwiseAbs().maxCoeff();
      hold_output = rig.simulated_output_on();
      resumer = std::thread([&] {
        std::this_thread::sleep_for(300ms);
        CHECK(last_committed == 5);  // nothing ran while paused
        control.resume();
      });
    } else {
      ++resumes;
    }
  };
  const runner::RunOutcome o = runner::run_campaign(r);
  if (resumer.joinable()) resumer.join();
  CHECK(energised_before);
  CHECK(holds == 1);
  CHECK(resumes == 1);
  CHECK(committed_during_hold == 5);  // the set point in progress when Pause came was finished
  CHECK(hold_current < 1e-6);
  CHECK_FALSE(hold_output);
  CHECK(o.status() == store::RunStatus::complete);
  CHECK(o.setpoints_done == o.setpoints_planned);
}

TEST_CASE("Abort while paused and Abort mid-run both end the run interrupted by SIGINT, coils at zero, resumable",
          "[live][runner]") {
  const bool while_paused = GENERATE(false, true);
  stop_signal::reset();
  TempDir dir;
  runner::RunRequest r = request(dir, "run");
  runner::RunControl control;
  r.control = &control;
  double current_after = -1;
  bool output_after = true;
  std::thread aborter;
  r.observer.after_setpoint = [&](int committed, runner::Rig&) {
    if (committed != 4) return;
    if (while_paused)
      control.pause();
    else
      runner::RunControl::abort();
  };
  r.observer.hold = [&](bool holding, int, runner::Rig&) {
    if (holding) aborter = std::thread([] { runner::RunControl::abort(); });  // from another thread, like the server
  };
  r.observer.before_teardown = [&](runner::Rig& rig) {
    current_after = rig.simulated_coil_currents_A().cwiseAbs().maxCoeff();
    output_after = rig.simulated_output_on();
  };
  const runner::RunOutcome o = runner::run_campaign(r);
  if (aborter.joinable()) aborter.join();
  CHECK(stop_signal::signal_number() == SIGINT);
  stop_signal::reset();
  CHECK(o.status() == store::RunStatus::interrupted);
  CHECK(o.signal == SIGINT);
  CHECK(o.setpoints_done == 4);
  CHECK(current_after < 1e-6);
  CHECK_FALSE(output_after);
  CHECK(store::RunStore::open(o.dir, true).meta(store::meta_key::status) == std::string("interrupted"));

  runner::RunRequest again;
  again.resume = o.dir;
  again.progress = false;
  const runner::RunOutcome done = runner::run_campaign(again);
  CHECK(done.status() == store::RunStatus::complete);
  CHECK(done.setpoints_done == done.setpoints_planned);
}

TEST_CASE("The publisher's feed carries the plan, every set point with supplies, progress, the fit and the end",
          "[live][runner]") {
  stop_signal::reset();
  TempDir dir;
  runner::RunRequest r = request(dir, "run");
  live::LiveFeed feed(100000);
  live::LivePublisher publisher(feed);
  int inner_calls = 0;
  runner::RunObserver inner;
  inner.after_setpoint = [&](int, runner::Rig&) { ++inner_calls; };
  r.observer = publisher.observer(inner);
  const runner::RunOutcome o = runner::run_campaign(r);
  publisher.finished(o);
  CHECK(inner_calls == o.setpoints_planned);  // the callbacks it wraps still run
  const auto all = feed.read_after(0, 1000000, 0ms);
  CHECK(all.closed);
  std::map<std::string, int> count;
  for (const auto& e : all.events) ++count[e->type];
  CHECK(count["plan"] == 1);
  CHECK(count["setpoint"] == o.setpoints_planned);
  CHECK(count["progress"] == o.setpoints_planned + 1);
  CHECK(count["fit"] > 0);
  CHECK(count["status"] == 1);
  CHECK(count["coils"] == 1);
  const auto state = nlohmann::json::parse(feed.state_json());
  CHECK(state["status"]["status"] == "complete");
  CHECK(state["progress"]["done"] == o.setpoints_planned);
  CHECK(state["progress"]["eta_s"] == 0.0);
  CHECK(state["coils"]["coils"]["output_on"] == false);
  CHECK(state["setpoint"]["supplies"].size() == 3);
  const std::string mode = state["setpoint"]["supplies"][0]["mode"];
  CHECK((mode == "CV" || mode == "CC"));
  CHECK(state["setpoint"]["sensors"]["rm3100"]["samples"].size() > 0);
  // The vector fit of a simulated sensor: its residual is the noise of a dwell mean, well under a µT.
  REQUIRE(state["fit"].contains("residual_rms_uT"));
  CHECK(state["fit"]["residual_rms_uT"].get<double>() > 0);
  CHECK(state["fit"]["residual_rms_uT"].get<double>() < 1.0);
  CHECK(state["fit"]["points"].get<int>() >= live::min_fit_points);
}

TEST_CASE("A browser that never reads, or dies mid-stream, costs the run nothing", "[live][runner][slow-client]") {
  stop_signal::reset();
  TempDir dir;
  // Without a live view, then with one and two bad clients: one that never reads (its server thread blocks in
  // a write, then gives up after the write timeout), one that reads a little and is killed (RST).
  // 200 set points: long enough (in virtual time, CPU-bound) for the stalled write to time out during the run.
  const Timed plain = timed_run(request(dir, "plain", 200));

  live::LiveFeed feed;
  live::LivePublisher publisher(feed);
  runner::RunControl control;
  live::LiveServerOptions options;
  options.address = live::parse_listen_address("127.0.0.1:0", false);
  options.write_timeout = 50ms;
  options.send_buffer_bytes = 4096;  // so that the stalled client's unread bytes fill the socket quickly
  live::LiveServer server(feed, &control, options);
  runner::RunRequest r = request(dir, "live", 200);
  r.observer = publisher.observer();
  // Before the coils are torn down the run waits (up to 10 s, timed and left out of the wall time) for the
  // server to drop both streams: on a loaded machine the stalled write may time out only near the end of
  // 0.2 s of campaign, and what is tested is that the drops need nothing from the run, not how soon they come.
  int dropped_during_run = -1;
  double waited_s = 0;
  r.observer.before_teardown = [&, inner = r.observer.before_teardown](runner::Rig& rig) {
    inner(rig);
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < 1000 && server.streams_dropped() < 2; ++i) std::this_thread::sleep_for(10ms);
    waited_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    dropped_during_run = server.streams_dropped();
  };
  r.control = &control;
  const int stalled = open_stream(server);
  const int killed = open_stream(server);
  r.observer.after_setpoint = [&, inner = r.observer.after_setpoint](int committed, runner::Rig& rig) {
    inner(committed, rig);
    if (committed == 10) {
      char buffer[512];
      CHECK(read(killed, buffer, sizeof buffer) > 0);
      const linger abort_close{1, 0};  // close with RST, as a killed browser's kernel would
      setsockopt(killed, SOL_SOCKET, SO_LINGER, &abort_close, sizeof abort_close);
      close(killed);
    }
  };
  const Timed with = timed_run(r);
  publisher.finished(with.outcome);
  CHECK(plain.outcome.status() == store::RunStatus::complete);
  CHECK(with.outcome.status() == store::RunStatus::complete);
  CHECK(with.outcome.setpoints_done == plain.outcome.setpoints_done);
  // The same campaign in the same virtual time; wall time within a generous bound of the plain run (the
  // machine is shared), far below what one blocked write (50 ms) per set point would add.
  CHECK(with.outcome.campaign_s == Approx(plain.outcome.campaign_s).margin(1e-6));
  const double blocked_cost_s = 0.05 * with.outcome.setpoints_done;
  INFO("plain " << plain.wall_s << " s, with bad clients " << with.wall_s - waited_s << " s (+" << waited_s
                << " s waiting for the drops)");
  CHECK(with.wall_s - waited_s < plain.wall_s * 1.5 + 0.25 * blocked_cost_s);
  // Both bad streams were dropped by the server while the coils were still up: the server's threads gave up
  // on them by themselves.
  INFO("dropped before teardown: " << dropped_during_run);
  CHECK(dropped_during_run == 2);
  CHECK(server.streams_dropped() == 2);
  server.stop(0ms);
  close(stalled);
}

TEST_CASE("Flagged samples and live warnings reach the feed as they happen", "[live][runner]") {
  stop_signal::reset();
  TempDir dir;
  runner::RunRequest r = request(dir, "run");
  // The RM3100 saturates from 10 s of virtual time on (a magnet brought near the sensor).
  r.sim_config = dir.write("magnet.toml", "[rm3100]\nfault = \"saturation\"\nfault_after_s = 10\n");
  live::LiveFeed feed(100000);
  live::LivePublisher publisher(feed);
  r.observer = publisher.observer();
  int first_flagged_setpoint = -1;
  std::uint64_t events_when_flagged = 0;
  r.observer.setpoint_committed = [&, inner = r.observer.setpoint_committed](const runner::CommittedSetpoint& c) {
    inner(c);
    for (const auto& s : c.samples)
      if (s.flags && first_flagged_setpoint < 0) {
        first_flagged_setpoint = c.setpoint.index;
        events_when_flagged = feed.last_id();
      }
  };
  const runner::RunOutcome o = runner::run_campaign(r);
  publisher.finished(o);
  REQUIRE(first_flagged_setpoint >= 0);
  const auto all = feed.read_after(0, 1000000, 0ms);
  bool warning_seen = false, flagged_seen = false;
  for (const auto& e : all.events) {
    const auto j = nlohmann::json::parse(e->data);
    if (e->type == "warning" && j["message"].get<std::string>().find("flagged saturated") != std::string::npos) {
      // The first one was published during that set point, not at the end of the run.
      if (!warning_seen) CHECK(e->id <= events_when_flagged);
      warning_seen = true;
    }
    if (e->type == "flagged" && j["sensor"] == "rm3100") {
      if (!flagged_seen) CHECK(j["index"] == first_flagged_setpoint);
      flagged_seen = true;
    }
  }
  CHECK(warning_seen);
  CHECK(flagged_seen);
}
