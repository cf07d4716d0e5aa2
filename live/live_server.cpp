// SPDX-License-Identifier: MIT
#include "live/live_server.hpp"

#include <fmt/format.h>

#include "live/live_routes.hpp"

namespace hh::live {

// cpp-httplib's request processing and routing, without its sockets: process_request is protected, so it is
// reached through a subclass. Its content-provider loop takes the server for stopped while svr_sock_ (never
// used otherwise: this server is never bound) is INVALID_SOCKET, so it is given a value other than that while
// it serves.
class RouteServer final : public httplib::Server {
 public:
  RouteServer() { svr_sock_ = 0; }
  ~RouteServer() override { svr_sock_ = INVALID_SOCKET; }
  RouteServer(const RouteServer&) = delete;
  RouteServer& operator=(const RouteServer&) = delete;
  void handle(httplib::Stream& stream) {
    bool closed = false;
    (void)process_request(stream, /*close_connection=*/true, closed, [](httplib::Request&) {});
  }
  void stopping() { svr_sock_ = INVALID_SOCKET; }  // a stream's loop ends at its next turn
};

LiveServer::LiveServer(LiveFeed& feed, runner::RunControl* control, LiveServerOptions options)
    : feed_(feed), options_(std::move(options)) {
  resolve_listen_address(options_.address, options_.bind_any);
  routes_.reset(new LiveRoutes{feed, control, options_.read_only, options_.max_streams});  // atomics: no move
  routes_->streams_need_thread = true;
  routes_->access.token = random_token();
  server_ = std::make_unique<RouteServer>();
  server_->set_payload_max_length(std::size_t{64} * 1024);  // the API takes no bodies worth more
  install_routes(*server_, *routes_);
  HttpFrontOptions front;
  front.workers = options_.workers;
  front.max_streams = options_.max_streams;
  front.max_connections = options_.max_connections;
  front.max_per_client = options_.max_per_client;
  front.request_timeout = options_.request_timeout;
  front.write_timeout = options_.write_timeout;
  front.send_buffer_bytes = options_.send_buffer_bytes;
  LiveRoutes& r = *routes_;
  RouteServer& s = *server_;
  front_ = std::make_unique<HttpFront>(
      options_.address.resolved_ip, options_.address.port, front,
      [&s](httplib::Stream& stream, bool as_stream) {
        set_stream_thread(as_stream);
        s.handle(stream);
      },
      // A stream gets a thread of its own only when the routes would serve it: an unauthorised /events request
      // is answered (403) by a worker and holds nothing.
      [&r](const RequestHead& head) {
        if (head.method != "GET" || head.path != "/events") return false;
        std::string token = head.header("x-harness-token");
        if (token.empty()) token = query_value(head.query, "token");
        return !access_refusal(r.access, head.header("host"), head.header("origin"), token);
      });
  const int port = front_->port();
  const std::string& ip = options_.address.resolved_ip;
  r.access.port = port;
  r.access.hosts = {fmt::format("localhost:{}", port)};
  if (ip == "0.0.0.0")
    r.access.any_ipv4_host = true;  // reached by whichever address of this host the client used
  else
    r.access.hosts.push_back(fmt::format("{}:{}", ip, port));
}

LiveServer::~LiveServer() { stop(std::chrono::milliseconds(0)); }

std::string LiveServer::url() const {
  const std::string& ip = options_.address.resolved_ip;
  return fmt::format("http://{}:{}/?token={}", ip == "0.0.0.0" ? "127.0.0.1" : ip, port(), routes_->access.token);
}

const std::string& LiveServer::token() const { return routes_->access.token; }
int LiveServer::streams() const { return routes_->streams.load(); }
int LiveServer::streams_dropped() const { return routes_->streams_dropped.load(); }

void LiveServer::stop(std::chrono::milliseconds flush) {
  if (stopped_) return;
  stopped_ = true;
  feed_.close();
  if (flush.count() > 0) (void)feed_.wait_delivered(flush);
  server_->stopping();
  front_->stop();
}

}  // namespace hh::live
