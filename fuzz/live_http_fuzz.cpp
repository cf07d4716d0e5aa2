// SPDX-License-Identifier: MIT
// libFuzzer target: the live view's HTTP request handling (`harness run --live` answers whoever reaches its
// port). Each input is the byte stream of one client connection, handed to cpp-httplib's request processing
// with the live view's routes installed, in memory: request line, headers (Last-Event-ID, the control header),
// bodies, keep-alive sequences of several requests. The feed holds a plan and a few set points and is closed,
// so an /events stream ends; the control endpoints reach a RunControl and the stop flag, reset each time. The
// routes check Host, Origin and the run's token as LiveServer's do (a fixed token here, in the corpus).
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>

#include "common/stop_signal.hpp"
#include "fuzz/fuzz_input.hpp"
#include "live/httplib.hpp"
#include "live/live_feed.hpp"
#include "live/live_routes.hpp"

namespace {

// One connection's bytes in, the answer out (bounded: a response is not allowed to grow without end).
class MemoryStream final : public httplib::Stream {
 public:
  explicit MemoryStream(std::string_view in) : in_(in) {}
  bool is_readable() const override { return pos_ < in_.size(); }
  bool is_writable() const override { return out_.size() < (1u << 22); }
  ssize_t read(char* ptr, size_t size) override {
    const size_t n = std::min(size, in_.size() - pos_);
    std::memcpy(ptr, in_.data() + pos_, n);
    pos_ += n;
    return static_cast<ssize_t>(n);
  }
  ssize_t write(const char* ptr, size_t size) override {
    if (!is_writable()) return -1;
    out_.append(ptr, size);
    return static_cast<ssize_t>(size);
  }
  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = "127.0.0.1";
    port = 40000;
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip = "127.0.0.1";
    port = 8080;
  }
  socket_t socket() const override { return INVALID_SOCKET; }

 private:
  std::string_view in_;
  size_t pos_ = 0;
  std::string out_;
};

// process_request is cpp-httplib's per-connection request loop; protected, so reached through a subclass.
class FuzzServer : public httplib::Server {
 public:
  bool handle(httplib::Stream& s) {
    bool closed = false;
    bool ok = true;
    // Keep-alive: several requests in one input, as a browser sends them.
    for (int i = 0; i < 8 && s.is_readable() && ok && !closed; ++i)
      ok = process_request(s, false, closed, [](httplib::Request&) {});
    return ok;
  }
};

struct Fixture {
  static constexpr const char* token = "0123456789abcdef0123456789abcdef";
  hh::live::LiveFeed feed{16};
  hh::runner::RunControl control;
  hh::live::LiveRoutes routes{feed, &control, false, 4};
  hh::live::LiveRoutes read_only_routes{feed, nullptr, true, 4};
  FuzzServer server, read_only;
  Fixture() {
    feed.publish("plan", R"({"planned":3,"sensors":["rm3100"]})", true);
    for (int i = 0; i < 20; ++i) feed.publish("setpoint", "{\"index\":" + std::to_string(i) + "}");
    feed.close();
    routes.poll = read_only_routes.poll = std::chrono::milliseconds(0);
    // The access rules of a server on 127.0.0.1:8080; the corpus's requests carry this token (some do not).
    for (auto* r : {&routes, &read_only_routes}) {
      r->access.token = token;
      r->access.hosts = {"127.0.0.1:8080", "localhost:8080"};
      r->access.port = 8080;
    }
    server.set_payload_max_length(64 * 1024);
    read_only.set_payload_max_length(64 * 1024);
    hh::live::install_routes(server, routes);
    hh::live::install_routes(read_only, read_only_routes);
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Fixture f;
  if (size == 0) return 0;
  // The first byte picks the server (with buttons, or read-only); the rest is the connection.
  const bool read_only = data[0] & 1;
  MemoryStream stream(hh::fuzz::text_of(data + 1, size - 1));
  (void)(read_only ? f.read_only : f.server).handle(stream);
  hh::stop_signal::reset();
  f.control.resume();
  return 0;
}
