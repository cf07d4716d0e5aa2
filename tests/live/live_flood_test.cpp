// SPDX-License-Identifier: MIT
// The live view under a flood: 200 idle connections that reconnect as soon as the server drops them, 10 clients
// sending a request a byte at a time, and 10 that ask for the page (with the token) and never read. While they
// keep at it, the page still loads and Pause, pressed over HTTP, holds a running simulated campaign's coils at
// zero; Abort, pressed the same way, ends it as Ctrl-C does. Before, cpp-httplib gave every connection a pool
// thread for its life: 56 of 64 page loads timed out.
#include <atomic>
#include <chrono>
#include <csignal>
#include <thread>
#include <vector>

#include <arpa/inet.h>
#include <catch2/catch.hpp>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include "common/stop_signal.hpp"
#include "live/httplib.hpp"
#include "live/live_feed.hpp"
#include "live/live_server.hpp"
#include "run_process.hpp"
#include "runner/campaign_runner.hpp"
#include "runner/rig.hpp"
#include "store/vocabulary.hpp"

using namespace hh;
using namespace std::chrono_literals;
using hh::test::TempDir;

namespace {

int connect_to(int port, int receive_buffer = 0) {
  const int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (receive_buffer > 0) setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &receive_buffer, sizeof receive_buffer);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    close(fd);
    return -1;
  }
  fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
  return fd;
}

// Keeps `idle` connections that send nothing, `slow` that send a request a byte every 100 ms, and `stalled`
// that send a whole page request and never read; each one the server closes is opened again at once.
class Flood {
 public:
  Flood(int port, std::string page_request, int idle, int slow, int stalled)
      : port_(port), request_(std::move(page_request)) {
    for (int i = 0; i < idle; ++i) clients_.push_back({Kind::idle, -1, 0});
    for (int i = 0; i < slow; ++i) clients_.push_back({Kind::slow, -1, 0});
    for (int i = 0; i < stalled; ++i) clients_.push_back({Kind::stalled, -1, 0});
    thread_ = std::thread([this] { run(); });
  }
  ~Flood() {
    stop_ = true;
    thread_.join();
    for (auto& c : clients_)
      if (c.fd >= 0) close(c.fd);
  }
  [[nodiscard]] int open_now() const { return open_.load(); }
  [[nodiscard]] long reconnects() const { return reconnects_.load(); }

 private:
  enum class Kind { idle, slow, stalled };
  struct Client {
    Kind kind;
    int fd;
    std::size_t sent;
  };
  void open(Client& c) {
    c.fd = connect_to(port_, c.kind == Kind::stalled ? 1024 : 0);
    c.sent = 0;
    if (c.fd >= 0 && c.kind == Kind::stalled) (void)!write(c.fd, request_.data(), request_.size());
  }
  void run() {
    auto next_byte = std::chrono::steady_clock::now();
    while (!stop_) {
      int n = 0;
      for (auto& c : clients_) {
        if (c.fd < 0) {
          open(c);
          ++reconnects_;
        }
        n += c.fd >= 0 ? 1 : 0;
      }
      open_ = n;
      const bool drip = std::chrono::steady_clock::now() >= next_byte;
      if (drip) next_byte += 100ms;
      for (auto& c : clients_) {
        if (c.fd < 0) continue;
        if (drip && c.kind == Kind::slow && c.sent < request_.size())
          c.sent += std::max<ssize_t>(0, write(c.fd, request_.data() + c.sent, 1));
        if (c.kind == Kind::stalled) continue;  // never reads
        // Closed by the server (a reset or an end of stream): open it again.
        pollfd p{c.fd, POLLIN, 0};
        if (poll(&p, 1, 0) > 0) {
          char buf[256];
          const ssize_t got = read(c.fd, buf, sizeof buf);
          if (got == 0 || (got < 0 && errno != EAGAIN)) {
            close(c.fd);
            c.fd = -1;
          }
        }
      }
      std::this_thread::sleep_for(2ms);
    }
  }
  int port_;
  std::string request_;
  std::vector<Client> clients_;
  std::atomic<bool> stop_{false};
  std::atomic<int> open_{0};
  std::atomic<long> reconnects_{0};
  std::thread thread_;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

TEST_CASE("Under 200 idle connections and 20 slow clients the page loads, and Pause and Abort take effect",
          "[live][flood]") {
  // The default caps hold the whole flood (each connection then lives its 2 s request timeout), and caps it
  // exceeds, under which each new connection evicts an older one of the same client.
  const int per_client = GENERATE(256, 32);
  INFO("max_per_client " << per_client);
  stop_signal::reset();
  TempDir dir;
  live::LiveFeed feed;
  runner::RunControl control;
  live::LiveServerOptions options;
  options.address = live::parse_listen_address("127.0.0.1:0", false);
  options.max_per_client = per_client;
  live::LiveServer server(feed, &control, options);
  const std::string host = "127.0.0.1:" + std::to_string(server.port());
  const std::string page_request = "GET /?token=" + server.token() + " HTTP/1.1\r\nHost: " + host + "\r\n\r\n";

  runner::RunRequest r;
  r.scenario_file = dir.write("flood.toml", R"(
[campaign]
name = "flood"
sample_rate_Hz = 10
[campaign.defaults]
settle_s = 0.3
dwell_s = 0.3
[campaign.sensors.rm3100]
[[step]]
kind = "sphere_sweep"
directions = 12
magnitude_uT = 50
)");
  r.sim = true;
  r.out_dir = dir.path() + "/run";
  r.progress = false;
  r.control = &control;
  double page_s = -1, pause_s = -1, abort_s = -1;
  int page_status = 0, pause_status = 0, abort_status = 0;
  long flood_reconnects = 0;
  double hold_current = -1;
  bool hold_output = true;
  int holds = 0;
  live::HttpFrontStats stats;
  std::unique_ptr<Flood> flood;
  r.observer.after_setpoint = [&](int committed, runner::Rig&) {
    if (committed != 3) return;
    // The campaign waits here, energised between set points, while the flood builds up.
    flood = std::make_unique<Flood>(server.port(), page_request, 200, 10, 10);
    for (int i = 0; i < 300 && flood->open_now() < 220; ++i) std::this_thread::sleep_for(10ms);
    std::this_thread::sleep_for(2500ms);  // past the request timeout: the slow ones have been dropped once
    httplib::Client client("127.0.0.1", server.port());
    client.set_connection_timeout(10, 0);
    client.set_read_timeout(10, 0);
    auto t0 = std::chrono::steady_clock::now();
    const auto page = client.Get(("/?token=" + server.token()).c_str());
    page_s = seconds_since(t0);
    page_status = page ? page->status : -1;
    t0 = std::chrono::steady_clock::now();
    const auto pause = client.Post(
        "/api/pause",
        {{"X-Harness-Live", "control"}, {"X-Harness-Token", server.token()}, {"Origin", "http://" + host}}, "",
        "text/plain");
    pause_s = seconds_since(t0);
    pause_status = pause ? pause->status : -1;
  };
  r.observer.hold = [&](bool holding, int, runner::Rig& rig) {
    if (!holding) return;
    ++holds;
    hold_current = rig.simulated_coil_currents_A().cwiseAbs().maxCoeff();
    hold_output = rig.simulated_output_on();
    httplib::Client client("127.0.0.1", server.port());
    client.set_connection_timeout(10, 0);
    client.set_read_timeout(10, 0);
    const auto t0 = std::chrono::steady_clock::now();
    const auto abort = client.Post("/api/abort", {{"X-Harness-Live", "control"}, {"X-Harness-Token", server.token()}},
                                   "", "text/plain");
    abort_s = seconds_since(t0);
    abort_status = abort ? abort->status : -1;
    stats = server.connection_stats();
    flood_reconnects = flood->reconnects();
  };
  const runner::RunOutcome o = runner::run_campaign(r);
  flood.reset();
  const int signal = stop_signal::signal_number();
  stop_signal::reset();
  INFO("page " << page_s << " s, pause " << pause_s << " s, abort " << abort_s << " s; flood reconnects "
               << flood_reconnects << "; server: " << stats.accepted << " accepted, " << stats.evicted << " evicted, "
               << stats.timed_out << " timed out, " << stats.held << " held");
  CHECK(page_status == 200);
  CHECK(pause_status == 200);
  CHECK(page_s < 1.0 * hh::test::time_factor());
  CHECK(pause_s < 1.0 * hh::test::time_factor());
  // Pause took effect: the set point in progress finished, then the coils were held at zero.
  CHECK(holds == 1);
  CHECK(hold_current < 1e-6);
  CHECK_FALSE(hold_output);
  // Abort through the same flood: the stop of SIGINT, the run interrupted after the 3 committed set points.
  CHECK(abort_status == 200);
  CHECK(abort_s < 1.0 * hh::test::time_factor());
  CHECK(signal == SIGINT);
  CHECK(o.status() == store::RunStatus::interrupted);
  CHECK(o.setpoints_done == 3);
  // The caps held and the flood was really there: dropped connections came back.
  CHECK(stats.held <= options.max_per_client + 1);
  if (per_client < 220) {
    CHECK(stats.held >= per_client - 1);
    CHECK(stats.evicted > 200);
  } else {
    CHECK(stats.held >= 200);
    CHECK(stats.timed_out >= 10);  // the slow senders, after 2 s
  }
  CHECK(flood_reconnects > 220);
}
