// SPDX-License-Identifier: MIT
// `harness run --live` from the command line: the refusals come before anything is built or energised (exit 2,
// no run directory), and a resumed run serves the view too.
#include <csignal>
#include <filesystem>
#include <regex>

#include <catch2/catch.hpp>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include "common/stop_signal.hpp"
#include "live/httplib.hpp"
#include "run_process.hpp"
#include "runner/campaign_runner.hpp"

using namespace hh;
using Catch::Matchers::Contains;
using hh::test::run_harness;
using hh::test::TempDir;

namespace {
std::string smoke() { return std::string(HARNESS_SOURCE_DIR) + "/scenarios/smoke.toml"; }
}  // namespace

TEST_CASE("harness run --live on a port in use: exit 2 before anything exists", "[live][cli]") {
  TempDir dir;
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  REQUIRE(bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0);
  REQUIRE(listen(fd, 1) == 0);
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  const std::string port = std::to_string(ntohs(a.sin_port));
  const std::string run = dir.path() + "/run";
  const auto r = run_harness({"run", smoke(), "--sim", "--out", run, "--live", port});
  close(fd);
  INFO(r.out << r.err);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("--live 127.0.0.1:" + port + ": cannot listen there") && Contains("in use"));
  CHECK_FALSE(std::filesystem::exists(run));
}

TEST_CASE("harness run --live refusals: not loopback without --bind-any, a bad port, options without --live",
          "[live][cli]") {
  TempDir dir;
  const std::string run = dir.path() + "/run";
  const auto any = run_harness({"run", smoke(), "--sim", "--out", run, "--live", "0.0.0.0:0"});
  CHECK(any.exit_code == 2);
  CHECK_THAT(any.err, Contains("not a loopback address") && Contains("--bind-any"));
  const auto port = run_harness({"run", smoke(), "--sim", "--out", run, "--live", "127.0.0.1:99999"});
  CHECK(port.exit_code == 2);
  CHECK_THAT(port.err, Contains("the port must be a number in [0, 65535]"));
  CHECK(run_harness({"run", smoke(), "--sim", "--out", run, "--live-read-only"}).exit_code == 2);
  CHECK(run_harness({"run", smoke(), "--sim", "--out", run, "--bind-any"}).exit_code == 2);
  CHECK_FALSE(std::filesystem::exists(run));
  const auto help = run_harness({"run", "--help"});
  CHECK_THAT(help.out, Contains("--live") && Contains("--live-read-only") && Contains("--bind-any") &&
                           Contains("Pause") && Contains("Abort"));
}

TEST_CASE("harness run --resume DIR --live serves the resumed session", "[live][cli]") {
  stop_signal::reset();
  TempDir dir;
  runner::RunRequest r;
  r.scenario_file = smoke();
  r.sim = true;
  r.out_dir = dir.path() + "/run";
  r.progress = false;
  r.observer.after_setpoint = [](int committed, runner::Rig&) {
    if (committed == 3) runner::RunControl::abort();
  };
  const runner::RunOutcome o = runner::run_campaign(r);
  stop_signal::reset();
  REQUIRE(o.status() == store::RunStatus::interrupted);
  const auto resumed = run_harness({"run", "--resume", o.dir.string(), "--live", "127.0.0.1:0", "--quiet"});
  INFO(resumed.out << resumed.err);
  CHECK((resumed.exit_code == 0 || resumed.exit_code == 5));
  CHECK_THAT(resumed.out, Contains("harness run: live view at http://127.0.0.1:") && Contains("run complete"));
}

TEST_CASE("harness run --live --bind-any warns, and its page still needs the token of the URL it prints",
          "[live][cli][access]") {
  TempDir dir;
  hh::test::BackgroundProcess run({HARNESS_BIN_PATH, "run", smoke(), "--sim", "--realtime", "--quiet", "--out",
                                   dir.path() + "/run", "--live", "0.0.0.0:0", "--bind-any"});
  REQUIRE(run.wait_for_output("live view at"));
  std::smatch m;
  const std::string out = run.out();
  REQUIRE(
      std::regex_search(out, m, std::regex("live view at http://127\\.0\\.0\\.1:([0-9]+)/\\?token=([0-9a-f]{32})")));
  const int port = std::stoi(m[1]);
  const std::string token = m[2];
  httplib::Client client("127.0.0.1", port);
  CHECK(client.Get("/")->status == 403);
  CHECK(client.Get("/api/state")->status == 403);
  CHECK(client.Get("/?token=" + token)->status == 200);
  run.signal(SIGINT);
  const auto r = run.finish();
  INFO(r.out << r.err);
  CHECK(r.exit_code == 130);
  CHECK_THAT(r.err, Contains("warning: --bind-any") && Contains("0.0.0.0:" + std::to_string(port)) &&
                        Contains("can pause and abort it"));
}

TEST_CASE("a request that arrived in time is answered even when the server was descheduled past its deadline",
          "[live][cli][loaded-host]") {
  // The server's poll thread closes a connection whose request has not arrived within 2 s; on a loaded host
  // that thread can itself be stopped past the deadline while the request waits in the socket. It must look at
  // what the socket holds before it expires the connection (a flood benchmark at a load of 19 lost a probe so).
  TempDir dir;
  hh::test::BackgroundProcess run({HARNESS_BIN_PATH, "run", smoke(), "--sim", "--realtime", "--quiet", "--out",
                                   dir.path() + "/run", "--live", "127.0.0.1:0"});
  REQUIRE(run.wait_for_output("live view at"));
  std::smatch m;
  const std::string out = run.out();
  REQUIRE(std::regex_search(out, m, std::regex("http://127\\.0\\.0\\.1:([0-9]+)/\\?token=([0-9a-f]{32})")));
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(std::stoi(m[1])));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  REQUIRE(connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0);
  usleep(200000);       // accepted by now: its 2 s have begun
  run.signal(SIGSTOP);  // the whole server descheduled...
  const std::string get =
      "GET /api/state?token=" + std::string(m[2]) + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::string(m[1]) + "\r\n\r\n";
  REQUIRE(write(fd, get.data(), get.size()) == static_cast<ssize_t>(get.size()));  // ...the request in time
  usleep(2500000);
  run.signal(SIGCONT);
  std::string reply;
  char buf[4096];
  for (ssize_t n; (n = read(fd, buf, sizeof buf)) > 0;) reply.append(buf, static_cast<std::size_t>(n));
  close(fd);
  INFO(reply.substr(0, 200));
  CHECK(reply.starts_with("HTTP/1.1 200"));
  run.signal(SIGINT);
  CHECK(run.finish().exit_code == 130);
}
