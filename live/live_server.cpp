// SPDX-License-Identifier: MIT
#include "live/live_server.hpp"

#include <cerrno>
#include <cstring>

#include <fmt/format.h>
#include <sys/socket.h>

#include "common/errors.hpp"
#include "live/live_routes.hpp"

namespace hh::live {

LiveServer::LiveServer(LiveFeed& feed, runner::RunControl* control, LiveServerOptions options)
    : feed_(feed), options_(std::move(options)) {
  resolve_listen_address(options_.address, options_.bind_any);
  routes_.reset(new LiveRoutes{feed, control, options_.read_only, options_.max_streams});  // atomics: no move
  server_ = std::make_unique<httplib::Server>();
  const int threads = options_.threads;
  server_->new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<std::size_t>(threads)); };
  server_->set_write_timeout(std::chrono::duration_cast<std::chrono::microseconds>(options_.write_timeout));
  server_->set_keep_alive_max_count(20);
  server_->set_payload_max_length(std::size_t{64} * 1024);  // the API takes no bodies worth more
  // cpp-httplib's default sets SO_REUSEPORT, with which a second process binds the same port without error:
  // SO_REUSEADDR only, so a port in use is refused.
  const int send_buffer = options_.send_buffer_bytes;
  server_->set_socket_options([send_buffer](int sock) {
    const int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    if (send_buffer > 0) setsockopt(sock, SOL_SOCKET, SO_SNDBUF, &send_buffer, sizeof send_buffer);
  });
  install_routes(*server_, *routes_);
  const auto& a = options_.address;
  errno = 0;
  if (a.port == 0) {
    port_ = server_->bind_to_any_port(a.resolved_ip);
  } else {
    port_ = server_->bind_to_port(a.resolved_ip, a.port) ? a.port : -1;
  }
  if (port_ <= 0) {
    const int err = errno;
    throw InputError(fmt::format("--live {}:{}: cannot listen there ({}); is another program using the port?", a.host,
                                 a.port, err ? std::strerror(err) : "bind failed"));
  }
  thread_ = std::thread([this] { server_->listen_after_bind(); });
  // cpp-httplib's stop() does nothing until the listening loop runs (it would then run for ever): wait for it.
  for (int i = 0; i < 5000 && !server_->is_running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

LiveServer::~LiveServer() { stop(std::chrono::milliseconds(0)); }

std::string LiveServer::url() const { return fmt::format("http://{}:{}/", options_.address.resolved_ip, port_); }

int LiveServer::streams() const { return routes_->streams.load(); }
int LiveServer::streams_dropped() const { return routes_->streams_dropped.load(); }

void LiveServer::stop(std::chrono::milliseconds flush) {
  if (!thread_.joinable()) return;
  feed_.close();
  if (flush.count() > 0) (void)feed_.wait_delivered(flush);
  server_->stop();
  thread_.join();
}

}  // namespace hh::live
