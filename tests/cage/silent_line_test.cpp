// SPDX-License-Identifier: MIT
// A whole RS-485 line going quiet during a hold (a cut pair, a dead converter), at the bus settings of
// cage/examples/lab-rtu.toml: supplies x and y on that line, z and the relay board behind a TCP gateway, all of
// them a `harness sim` process. Between the harness and the simulator's pty sits this test's own pty peer, which
// forwards every byte until the line is cut and from then on answers nothing.
//
// The safe stop must give the silent line's transactions one try each once the first one went unanswered,
// ramp z down while x and y time out, open every relay, and exit 4 promptly (before: every unit's full
// retries, 6.4 s of stop at these settings, z waiting behind them).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <mutex>
#include <regex>
#include <thread>

#include <catch2/catch.hpp>
#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include "cage/modbus_bus.hpp"
#include "cage/modbus_supply.hpp"
#include "common/file_text.hpp"
#include "run_process.hpp"
#include "tests/cage/sim_fixture.hpp"

using hh::test::BackgroundProcess;
using hh::test::ProcessResult;
using hh::test::TempDir;

namespace {

const std::string harness = HARNESS_BIN_PATH;

double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

void make_raw(int fd) {
  termios tio{};
  tcgetattr(fd, &tio);
  cfmakeraw(&tio);
  tcsetattr(fd, TCSANOW, &tio);
}

// A pty whose slave the harness opens as its serial port; a thread copies bytes between its master and the
// simulator's pty in both directions until cut() — from then on every request is swallowed, and the time
// each one began is kept (a burst after 20 ms of quiet is one request: the harness writes a frame at once,
// and waits at least its response timeout before the next).
class LinePeer {
 public:
  explicit LinePeer(const std::string& sim_device) {
    master_ = posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
    REQUIRE(master_ >= 0);
    REQUIRE(grantpt(master_) == 0);
    REQUIRE(unlockpt(master_) == 0);
    char name[128] = {};
    REQUIRE(ptsname_r(master_, name, sizeof name) == 0);
    device_ = name;
    // Held open so the master never sees a hang-up between the harness's sessions.
    keep_ = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC);
    REQUIRE(keep_ >= 0);
    make_raw(keep_);
    sim_ = ::open(sim_device.c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC);
    REQUIRE(sim_ >= 0);
    make_raw(sim_);
    thread_ = std::thread([this] { pump(); });
  }
  ~LinePeer() {
    stop_ = true;
    thread_.join();
    for (int fd : {master_, keep_, sim_}) ::close(fd);
  }
  [[nodiscard]] const std::string& device() const { return device_; }
  void cut() { cut_ = true; }
  [[nodiscard]] std::vector<double> swallowed_s() const {
    std::lock_guard lock(mutex_);
    return swallowed_s_;
  }

 private:
  void pump() {
    char buf[512];
    double last_byte_s = 0;
    while (!stop_) {
      pollfd p[2] = {{master_, POLLIN, 0}, {sim_, POLLIN, 0}};
      if (::poll(p, 2, 20) <= 0) continue;
      if (p[0].revents & POLLIN) {
        const ssize_t n = ::read(master_, buf, sizeof buf);
        if (n > 0) {
          const double t = now_s();
          if (!cut_) {
            (void)!::write(sim_, buf, static_cast<std::size_t>(n));
          } else if (t - last_byte_s > 0.02) {
            std::lock_guard lock(mutex_);
            swallowed_s_.push_back(t);
          }
          last_byte_s = t;
        }
      }
      if (p[1].revents & POLLIN) {
        const ssize_t n = ::read(sim_, buf, sizeof buf);
        if (n > 0 && !cut_) (void)!::write(master_, buf, static_cast<std::size_t>(n));
      }
    }
  }

  int master_ = -1, keep_ = -1, sim_ = -1;
  std::string device_;
  std::atomic<bool> stop_{false}, cut_{false};
  mutable std::mutex mutex_;
  std::vector<double> swallowed_s_;
  std::thread thread_;
};

}  // namespace

TEST_CASE("a silent RS-485 line: one try per device, the healthy axis down at once, exit 4 promptly",
          "[cage][cli][safe-stop][rtu]") {
  TempDir dir;
  BackgroundProcess sim({harness, "sim", "--rtu", "--listen", "127.0.0.1:0", "--rtu-link", dir.path() + "/rtu"});
  REQUIRE(sim.wait_for_output("serving until"));
  std::smatch m;
  const std::string said = sim.out();
  REQUIRE(std::regex_search(said, m, std::regex("Modbus TCP on 127\\.0\\.0\\.1:([0-9]+)")));
  const std::string port = m[1];
  LinePeer line(dir.path() + "/rtu");

  // sim.toml with lab-rtu.toml's [bus]; x and y on the serial line, z and the relay board on TCP.
  const hh::cage::BusSettings lab =
      hh::cage::test::config_from(hh::read_text_file(hh::cage::test::example_path("lab-rtu.toml"))).bus;
  std::string text = hh::read_text_file(hh::cage::test::example_path("sim.toml"));
  text = std::regex_replace(text, std::regex("response_timeout_s = [0-9.]+"),
                            fmt::format("response_timeout_s = {}", lab.response_timeout_s));
  text = std::regex_replace(text, std::regex("\nretries = [0-9]+"), fmt::format("\nretries = {}", lab.retries));
  text = std::regex_replace(text, std::regex("retry_backoff_s = [0-9.]+"),
                            fmt::format("retry_backoff_s = {}", lab.retry_backoff_s));
  const std::string tcp_only =
      dir.write("tcp.toml", std::regex_replace(text, std::regex("127\\.0\\.0\\.1:1502"), "127.0.0.1:" + port));
  text = std::regex_replace(text, std::regex("\"tcp:127\\.0\\.0\\.1:1502\\?unit=1\""),
                            "\"rtu:" + line.device() + "?baud=115200&slave=1\"");
  text = std::regex_replace(text, std::regex("\"tcp:127\\.0\\.0\\.1:1502\\?unit=2\""),
                            "\"rtu:" + line.device() + "?baud=115200&slave=2\"");
  text = std::regex_replace(text, std::regex("127\\.0\\.0\\.1:1502"), "127.0.0.1:" + port);
  const std::string mixed = dir.write("mixed.toml", text);

  BackgroundProcess set({harness, "cage", "set", "--cage", mixed, "--field", "0,0,0"});
  REQUIRE(set.wait_for_output("holding until"));

  // z as the gateway reports it, read by this test on its own connection while the harness stops.
  const hh::cage::CageConfig watch = hh::cage::load_cage_config(tcp_only);
  hh::SteadyClock clock;
  auto bus = std::make_shared<hh::cage::ModbusBus>(watch.axes[2].endpoint, watch.bus, clock);
  hh::cage::ModbusSupply z(watch.axes[2], bus, clock);
  REQUIRE(z.read().output_on);
  REQUIRE(z.read().current_set_A > 0.1);

  const double cut_s = now_s();
  line.cut();
  double z_down_s = 0;
  while (now_s() - cut_s < 30 * hh::test::time_factor()) {
    const auto r = z.read();
    if (r.current_set_A == 0 || !r.output_on) {
      z_down_s = now_s();
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const ProcessResult r = set.finish();
  const double exit_s = now_s();
  INFO(r.out << r.err);
  CHECK(r.exit_code == 4);

  const std::vector<double> swallowed = line.swallowed_s();
  REQUIRE(swallowed.size() >= static_cast<std::size_t>(lab.retries + 1));
  // The hold's read of x gets its retries (a single lost frame must not stop a campaign); the stop begins when
  // its last attempt has timed out.
  const double stop_s = swallowed[static_cast<std::size_t>(lab.retries)] + lab.response_timeout_s;
  INFO(
      fmt::format("from the cut: first unanswered request {:.2f} s, stop began {:.2f} s, z at zero {:.2f} s, exit "
                  "{:.2f} s; {} requests unanswered",
                  swallowed.front() - cut_s, stop_s - cut_s, z_down_s - cut_s, exit_s - cut_s, swallowed.size()));
  // Then one try each on the silent line: x's and y's ramp step and output-off, nothing more.
  CHECK(swallowed.size() <= static_cast<std::size_t>(lab.retries + 1 + 4));
  // z ramps down while x and y time out (it waited behind them: 3 s and more).
  REQUIRE(z_down_s > 0);
  CHECK(z_down_s - stop_s < 0.8 * hh::test::time_factor());
  // The stop ends in well under 4 s (two response timeouts per silent supply).
  CHECK(exit_s - stop_s < 4.0 * hh::test::time_factor());

  // What the harness could reach is off: z, and every relay, so no coil carries current; x and y, which the cut
  // line never heard, are named to be switched off by hand.
  const hh::cage::SupplyReadback after = z.read();
  CHECK_FALSE(after.output_on);
  const ProcessResult status = hh::test::run_process({harness, "cage", "status", "--cage", tcp_only, "--json"});
  CHECK(status.out.find("\"closed_relays\": []") != std::string::npos);
  for (const std::string axis : {"x", "y"}) CHECK(r.err.find(fmt::format("axis {}: ", axis)) != std::string::npos);
  CHECK(r.err.find("its relays are open, so the coil carries no current, but switch the supply off by hand") !=
        std::string::npos);
  // Tidy up through the gateway, which reaches x and y too.
  CHECK(hh::test::run_process({harness, "cage", "off", "--cage", tcp_only}).exit_code == 0);
  sim.signal(SIGTERM);
  (void)sim.finish();
}
