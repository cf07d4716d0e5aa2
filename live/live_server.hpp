// SPDX-License-Identifier: MIT
#pragma once
// The live view's server: the routes of live_routes.hpp behind the front end of http_front.hpp (one poll thread
// owns the sockets, a few workers answer whole requests, each stream has a thread of its own), bound in the
// constructor (so a port in use is a clear hh::InputError before anything is energised), serving a LiveFeed.
// Each server has its own random token, which every request must carry (url() includes it).
#include <chrono>
#include <memory>
#include <string>

#include "live/http_front.hpp"
#include "live/listen_address.hpp"
#include "live/live_feed.hpp"
#include "runner/campaign_runner.hpp"

namespace hh::live {

struct LiveRoutes;
class RouteServer;

struct LiveServerOptions {
  ListenAddress address;  // from parse_listen_address
  bool bind_any = false;
  bool read_only = false;
  int workers = 4;      // threads answering whole requests (never held by a client)
  int max_streams = 4;  // /events streams at once, each on a thread of its own
  int max_connections = 512;
  int max_per_client = 256;
  std::chrono::milliseconds request_timeout{2000};  // a request must arrive whole within this of the connection
  std::chrono::milliseconds write_timeout{5000};    // a browser that takes no data for this long is dropped
  int send_buffer_bytes = 0;                        // SO_SNDBUF of each connection; 0: the system's (tests: small)
};

class LiveServer {
 public:
  LiveServer(LiveFeed& feed, runner::RunControl* control, LiveServerOptions options);
  ~LiveServer();
  LiveServer(const LiveServer&) = delete;
  LiveServer& operator=(const LiveServer&) = delete;

  [[nodiscard]] int port() const { return front_->port(); }
  // http://ADDRESS:PORT/?token=TOKEN (for a server bound to 0.0.0.0: 127.0.0.1, reachable from this host).
  [[nodiscard]] std::string url() const;
  [[nodiscard]] const std::string& token() const;
  [[nodiscard]] const std::string& bound_ip() const { return options_.address.resolved_ip; }
  [[nodiscard]] int streams() const;
  [[nodiscard]] int streams_dropped() const;
  [[nodiscard]] HttpFrontStats connection_stats() const { return front_->stats(); }
  // Gives the browsers up to `flush` to receive the last events (the final status), then stops serving.
  void stop(std::chrono::milliseconds flush = std::chrono::milliseconds(2000));

 private:
  LiveFeed& feed_;
  LiveServerOptions options_;
  std::unique_ptr<LiveRoutes> routes_;
  std::unique_ptr<RouteServer> server_;
  std::unique_ptr<HttpFront> front_;
  bool stopped_ = false;
};

}  // namespace hh::live
