// SPDX-License-Identifier: MIT
#pragma once
// The live view's server: cpp-httplib on its own threads, bound in the constructor (so a port in use is a
// clear hh::InputError before anything is energised), serving the routes of live_routes.hpp from a LiveFeed.
#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include "live/listen_address.hpp"
#include "live/live_feed.hpp"
#include "runner/campaign_runner.hpp"

namespace httplib {
class Server;
}

namespace hh::live {

struct LiveRoutes;

struct LiveServerOptions {
  ListenAddress address;  // from parse_listen_address
  bool bind_any = false;
  bool read_only = false;
  int threads = 8;
  int max_streams = 4;
  std::chrono::milliseconds write_timeout{5000};  // a browser that takes no data for this long is dropped
  int send_buffer_bytes = 0;                      // SO_SNDBUF of each connection; 0: the system's (tests: small)
};

class LiveServer {
 public:
  LiveServer(LiveFeed& feed, runner::RunControl* control, LiveServerOptions options);
  ~LiveServer();
  LiveServer(const LiveServer&) = delete;
  LiveServer& operator=(const LiveServer&) = delete;

  [[nodiscard]] int port() const { return port_; }
  [[nodiscard]] std::string url() const;
  [[nodiscard]] int streams() const;
  [[nodiscard]] int streams_dropped() const;
  // Gives the browsers up to `flush` to receive the last events (the final status), then stops serving.
  void stop(std::chrono::milliseconds flush = std::chrono::milliseconds(2000));

 private:
  LiveFeed& feed_;
  LiveServerOptions options_;
  std::unique_ptr<LiveRoutes> routes_;
  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
  int port_ = 0;
};

}  // namespace hh::live
