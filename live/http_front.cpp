// SPDX-License-Identifier: MIT
#include "live/http_front.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>

#include <arpa/inet.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include "common/errors.hpp"

namespace hh::live {
namespace {

using Clock = std::chrono::steady_clock;

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return std::string(s);
}

// The request line and the headers (up to the blank line); false for a request line that is not one.
bool parse_head(std::string_view text, RequestHead& head) {
  const auto eol = text.find("\r\n");
  const std::string_view line = text.substr(0, eol);
  const auto sp1 = line.find(' ');
  const auto sp2 = line.rfind(' ');
  if (sp1 == std::string_view::npos || sp2 == sp1 || !line.substr(sp2 + 1).starts_with("HTTP/")) return false;
  head.method = std::string(line.substr(0, sp1));
  head.target = std::string(line.substr(sp1 + 1, sp2 - sp1 - 1));
  const auto q = head.target.find('?');
  head.path = head.target.substr(0, q);
  head.query = q == std::string::npos ? std::string() : head.target.substr(q + 1);
  for (std::size_t at = eol + 2; at < text.size();) {
    const auto end = text.find("\r\n", at);
    const std::string_view h = text.substr(at, end == std::string_view::npos ? std::string_view::npos : end - at);
    if (h.empty()) break;
    if (const auto colon = h.find(':'); colon != std::string_view::npos)
      head.headers.emplace(lower(std::string(h.substr(0, colon))), trim(h.substr(colon + 1)));
    if (end == std::string_view::npos) break;
    at = end + 2;
  }
  return true;
}

const char* status_text(int status) {
  switch (status) {
    case 408:
      return "Request Timeout";
    case 413:
      return "Payload Too Large";
    case 431:
      return "Request Header Fields Too Large";
    case 503:
      return "Service Unavailable";
    default:
      return "Bad Request";
  }
}

// An answer the poll thread gives by itself, without a worker.
std::string plain_answer(int status, const std::string& reason) {
  const std::string body = reason + "\n";
  return fmt::format(
      "HTTP/1.1 {} {}\r\nContent-Type: text/plain; charset=utf-8\r\nContent-Length: {}\r\nConnection: close\r\n"
      "Cache-Control: no-store\r\n\r\n{}",
      status, status_text(status), body.size(), body);
}

int wait_for(int fd, short events, std::chrono::milliseconds timeout) {
  pollfd p{fd, events, 0};
  for (;;) {
    const int rc = ::poll(&p, 1, static_cast<int>(timeout.count()));
    if (rc < 0 && errno == EINTR) continue;
    return rc > 0 && (p.revents & (events | POLLERR | POLLHUP)) ? 1 : rc;
  }
}

// One request's bytes in memory, the answer into a string: what the workers give cpp-httplib.
class MemoryStream final : public httplib::Stream {
 public:
  MemoryStream(const std::string& in, std::string client) : in_(in), client_(std::move(client)) {}
  bool is_readable() const override { return pos_ < in_.size(); }
  bool is_writable() const override { return true; }
  ssize_t read(char* ptr, size_t size) override {
    const size_t n = std::min(size, in_.size() - pos_);
    std::memcpy(ptr, in_.data() + pos_, n);
    pos_ += n;
    return static_cast<ssize_t>(n);
  }
  ssize_t write(const char* ptr, size_t size) override {
    out_.append(ptr, size);
    return static_cast<ssize_t>(size);
  }
  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = client_;
    port = 0;
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip.clear();
    port = 0;
  }
  socket_t socket() const override { return INVALID_SOCKET; }
  std::string take() { return std::move(out_); }

 private:
  const std::string& in_;
  std::string client_;
  size_t pos_ = 0;
  std::string out_;
};

// A stream's connection: the request already read comes from memory, the answer goes to the socket, each write
// waiting at most the write timeout for room.
class StreamSocket final : public httplib::Stream {
 public:
  StreamSocket(int fd, const std::string& request, std::string client, std::chrono::milliseconds write_timeout)
      : fd_(fd), in_(request), client_(std::move(client)), timeout_(write_timeout) {}
  bool is_readable() const override { return pos_ < in_.size(); }
  bool is_writable() const override { return wait_for(fd_, POLLOUT, timeout_) > 0; }
  ssize_t read(char* ptr, size_t size) override {
    const size_t n = std::min(size, in_.size() - pos_);
    std::memcpy(ptr, in_.data() + pos_, n);
    pos_ += n;
    return static_cast<ssize_t>(n);
  }
  ssize_t write(const char* ptr, size_t size) override {
    size_t done = 0;
    while (done < size) {
      if (wait_for(fd_, POLLOUT, timeout_) <= 0) return -1;  // the browser took nothing for the whole timeout
      const ssize_t n = ::send(fd_, ptr + done, size - done, MSG_NOSIGNAL | MSG_DONTWAIT);
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
      if (n <= 0) return -1;
      done += static_cast<size_t>(n);
    }
    return static_cast<ssize_t>(size);
  }
  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = client_;
    port = 0;
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip.clear();
    port = 0;
  }
  socket_t socket() const override { return INVALID_SOCKET; }

 private:
  int fd_;
  const std::string& in_;
  std::string client_;
  std::chrono::milliseconds timeout_;
  size_t pos_ = 0;
};

}  // namespace

std::string RequestHead::header(const std::string& lower_name) const {
  const auto it = headers.find(lower_name);
  return it == headers.end() ? std::string() : it->second;
}

HttpFront::HttpFront(const std::string& ip, int port, HttpFrontOptions options, Process process, IsStream is_stream)
    : options_(options), process_(std::move(process)), is_stream_(std::move(is_stream)) {
  auto fail = [&](const char* what) {
    const int err = errno;
    if (listen_fd_ >= 0) ::close(listen_fd_);
    throw InputError(fmt::format("--live {}:{}: cannot listen there ({}: {}); is another program using the port?", ip,
                                 port, what, std::strerror(err)));
  };
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (listen_fd_ < 0) fail("socket");
  // SO_REUSEADDR only (a restarted run rebinds its port at once); never SO_REUSEPORT, with which a second process
  // could bind a port already in use without an error.
  const int yes = 1;
  ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  if (options_.send_buffer_bytes > 0)
    ::setsockopt(listen_fd_, SOL_SOCKET, SO_SNDBUF, &options_.send_buffer_bytes, sizeof options_.send_buffer_bytes);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::inet_pton(AF_INET, ip.c_str(), &a.sin_addr) != 1) {
    errno = EINVAL;
    fail("address");
  }
  if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) fail("bind");
  if (::listen(listen_fd_, 512) != 0) fail("listen");
  socklen_t len = sizeof a;
  ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len);
  port_ = ntohs(a.sin_port);
  if (::pipe2(wake_, O_CLOEXEC | O_NONBLOCK) != 0) fail("pipe");
  for (int i = 0; i < std::max(1, options_.workers); ++i) workers_.emplace_back([this] { worker_loop(); });
  poll_thread_ = std::thread([this] { poll_loop(); });
}

HttpFront::~HttpFront() {
  stop();
  for (int fd : {listen_fd_, wake_[0], wake_[1]})
    if (fd >= 0) ::close(fd);
}

HttpFrontStats HttpFront::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

void HttpFront::wake() {
  const char c = 1;
  (void)!::write(wake_[1], &c, 1);
}

void HttpFront::stop() {
  if (stopping_.exchange(true)) return;
  wake();
  {
    std::lock_guard lock(mutex_);
    jobs_ready_.notify_all();
    for (const auto& [fd, client] : stream_fds_) ::shutdown(fd, SHUT_RDWR);  // a blocked write fails at once
  }
  if (poll_thread_.joinable()) poll_thread_.join();
  for (auto& w : workers_) w.join();
  std::map<std::uint64_t, std::thread> streams;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [fd, client] : stream_fds_) ::shutdown(fd, SHUT_RDWR);
    streams.swap(stream_threads_);
  }
  for (auto& [serial, t] : streams) t.join();
}

void HttpFront::poll_loop() {
  std::vector<pollfd> fds;
  std::vector<std::uint64_t> ids;
  while (!stopping_) {
    // Answers the workers finished, and streams that ended.
    {
      std::lock_guard lock(mutex_);
      for (auto& [id, answer] : done_) {
        const auto it = connections_.find(id);
        if (it == connections_.end()) continue;
        it->second.out = std::move(answer);
        it->second.sent = 0;
        it->second.state = State::writing;
        it->second.deadline = Clock::now() + options_.write_timeout;
      }
      done_.clear();
      for (const auto serial : finished_streams_) {
        const auto t = stream_threads_.find(serial);
        if (t == stream_threads_.end()) continue;
        t->second.join();  // it has returned, or is returning
        stream_threads_.erase(t);
      }
      finished_streams_.clear();
      stats_.held = static_cast<int>(connections_.size() + stream_fds_.size());
      stats_.streams = static_cast<int>(stream_fds_.size());
    }
    const auto now = Clock::now();
    auto next = now + std::chrono::seconds(1);
    fds.assign(1, {listen_fd_, POLLIN, 0});
    fds.push_back({wake_[0], POLLIN, 0});
    ids.assign(2, 0);
    std::vector<std::uint64_t> expired;
    for (auto& [id, c] : connections_) {
      if (c.state == State::working) continue;
      if (now >= c.deadline) {
        expired.push_back(id);
        continue;
      }
      next = std::min(next, c.deadline);
      fds.push_back({c.fd, static_cast<short>(c.state == State::writing ? POLLOUT : POLLIN), 0});
      ids.push_back(id);
    }
    for (const auto id : expired) {
      Connection& c = connections_.at(id);
      // First what the socket holds: this thread may itself have been descheduled past the deadline (a loaded
      // host) while the request, or the client's reading of the answer, was done in time.
      if (c.state == State::reading)
        read_from(id, c);
      else if (c.state == State::writing)
        write_to(c);
      if (c.fd < 0) {
        connections_.erase(id);
        continue;
      }
      // It moved on: dispatched, or answered (lingering, with a fresh deadline).
      if (c.state == State::working || Clock::now() < c.deadline) continue;
      if (c.state == State::reading && !c.in.empty()) {
        // Part of a request, too slowly: say so (best effort) before closing.
        const std::string a = plain_answer(408, "the request did not arrive in time");
        (void)!::send(c.fd, a.data(), a.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
      }
      if (c.state == State::reading) {
        std::lock_guard lock(mutex_);
        ++stats_.timed_out;
      }
      close_connection(id);
      connections_.erase(id);
    }
    const auto wait_ms = std::chrono::duration_cast<std::chrono::milliseconds>(next - now).count() + 1;
    const int rc = ::poll(fds.data(), fds.size(), static_cast<int>(std::max<long long>(wait_ms, 1)));
    if (rc < 0) continue;
    if (fds[1].revents & POLLIN) {
      char drain[64];
      while (::read(wake_[0], drain, sizeof drain) > 0) {
      }
    }
    for (std::size_t k = 2; k < fds.size(); ++k) {
      if (!fds[k].revents) continue;
      const auto it = connections_.find(ids[k]);
      if (it == connections_.end()) continue;
      Connection& c = it->second;
      if (c.state == State::writing)
        write_to(c);
      else if (c.state == State::reading || c.state == State::closing)
        read_from(ids[k], c);
      if (c.fd < 0) connections_.erase(ids[k]);
    }
    if (fds[0].revents & POLLIN) accept_all();
  }
  for (auto& [id, c] : connections_)
    if (c.fd >= 0) ::close(c.fd);
  connections_.clear();
}

void HttpFront::accept_all() {
  // A few at a time: between two batches the connections already held are read, so that a browser's request,
  // which follows its connection at once, is in before a flood's later connections could evict it.
  for (int batch = 0; batch < 16; ++batch) {
    sockaddr_in peer{};
    socklen_t len = sizeof peer;
    const int fd = ::accept4(listen_fd_, reinterpret_cast<sockaddr*>(&peer), &len, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) {
      if (errno == EINTR || errno == ECONNABORTED) continue;
      return;  // EAGAIN, or out of descriptors: the backlog keeps the rest
    }
    char text[INET_ADDRSTRLEN] = {};
    ::inet_ntop(AF_INET, &peer.sin_addr, text, sizeof text);
    const std::string client = text;
    make_room(client);
    Connection c;
    c.fd = fd;
    c.client = client;
    c.since = Clock::now();
    c.deadline = c.since + options_.request_timeout;
    const std::uint64_t id = next_id_++;
    {
      std::lock_guard lock(mutex_);
      ++stats_.accepted;
    }
    Connection& held = connections_.emplace(id, std::move(c)).first->second;
    read_from(id, held);  // the request may be there already
    if (held.fd < 0) connections_.erase(id);
  }
}

void HttpFront::make_room(const std::string& client) {
  // Connections held per client (streams included), and the oldest one of each that can go: one not being
  // answered by a worker nor streaming, preferring one that has sent nothing.
  std::map<std::string, int> held;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [fd, who] : stream_fds_) ++held[who];
  }
  for (const auto& [id, c] : connections_) ++held[c.client];
  int total = 0;
  for (const auto& [who, n] : held) total += n;
  // Which of a client's connections goes first: one already answered (lingering), then one that has sent
  // nothing for a while, then one sending its request slowly, then one taking its answer slowly, and only then
  // one just opened (its request is likely on the way: a browser's follows its connection at once); the
  // oldest of a kind first. One being answered by a worker is never closed.
  const auto now = Clock::now();
  auto rank = [&](const Connection& c) {
    if (c.state == State::closing) return 0;
    if (c.state == State::reading && c.in.empty()) return now - c.since > std::chrono::milliseconds(100) ? 1 : 4;
    if (c.state == State::reading) return 2;
    return 3;  // writing
  };
  auto evict_from = [&](const std::string& who) {
    std::uint64_t victim = 0;
    int victim_rank = 5;
    for (const auto& [id, c] : connections_) {  // ids grow with time: the first of a rank is its oldest
      if (c.client != who || c.state == State::working) continue;
      if (const int k = rank(c); k < victim_rank) {
        victim = id;
        victim_rank = k;
      }
    }
    if (victim == 0) return false;
    close_connection(victim);
    connections_.erase(victim);
    --held[who];
    --total;
    std::lock_guard lock(mutex_);
    ++stats_.evicted;
    return true;
  };
  if (held[client] >= options_.max_per_client) (void)evict_from(client);
  while (total >= options_.max_connections) {
    std::string busiest;
    int most = 0;
    for (const auto& [who, n] : held)
      if (n > most) {
        most = n;
        busiest = who;
      }
    if (busiest.empty() || !evict_from(busiest)) break;
  }
}

void HttpFront::read_from(std::uint64_t id, Connection& c) {
  char buf[4096];
  for (;;) {
    const ssize_t n = ::recv(c.fd, buf, sizeof buf, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno == EAGAIN) return;
    if (n <= 0) {  // the client went away (or, closing: has read the answer)
      close_connection(id);
      return;
    }
    if (c.state == State::closing) continue;  // what a client sends after its answer is dropped
    c.in.append(buf, static_cast<size_t>(n));
    if (c.wanted == 0) {
      const auto end = c.in.find("\r\n\r\n");
      if (end == std::string::npos) {
        if (c.in.size() > options_.max_header_bytes) return answer_now(c, 431, "request headers too long");
        continue;
      }
      RequestHead head;
      if (!parse_head(std::string_view(c.in).substr(0, end + 2), head))
        return answer_now(c, 400, "not an HTTP request");
      if (!head.header("transfer-encoding").empty())
        return answer_now(c, 400, "a request body needs a Content-Length");
      std::size_t body = 0;
      if (const std::string length = head.header("content-length"); !length.empty()) {
        try {
          std::size_t used = 0;
          body = std::stoull(length, &used);
          if (used != length.size()) throw std::invalid_argument("length");
        } catch (const std::exception&) {
          return answer_now(c, 400, "a Content-Length that is not a number");
        }
        if (body > options_.max_body_bytes) return answer_now(c, 413, "request body too large");
      }
      c.wanted = end + 4 + body;
    }
    if (c.in.size() >= c.wanted) {
      RequestHead head;
      (void)parse_head(c.in, head);
      c.in.resize(c.wanted);
      return dispatch(id, c, head);
    }
  }
}

void HttpFront::dispatch(std::uint64_t id, Connection& c, const RequestHead& head) {
  if (is_stream_ && is_stream_(head)) {
    std::unique_lock lock(mutex_);
    if (stopping_ || static_cast<int>(stream_fds_.size()) >= options_.max_streams) {
      lock.unlock();
      return answer_now(c, 503, "too many live streams open");
    }
    // The connection leaves the poll thread: its thread writes to it directly.
    const int fd = c.fd;
    const int flags = ::fcntl(fd, F_GETFL);
    ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
    stream_fds_.emplace(fd, c.client);
    std::string request = std::move(c.in);
    c.fd = -1;  // erased by the caller
    const std::uint64_t serial = next_stream_++;
    stream_threads_.emplace(serial, std::thread([this, serial, fd, request = std::move(request)]() mutable {
                              run_stream(serial, fd, request);
                            }));
    return;
  }
  c.state = State::working;
  std::lock_guard lock(mutex_);
  jobs_.push_back({id, std::move(c.in), c.client});
  jobs_ready_.notify_one();
}

void HttpFront::answer_now(Connection& c, int status, const std::string& reason) {
  c.out = plain_answer(status, reason);
  c.sent = 0;
  c.state = State::writing;
  c.deadline = Clock::now() + options_.write_timeout;
  write_to(c);
}

void HttpFront::write_to(Connection& c) {
  while (c.sent < c.out.size()) {
    const ssize_t n = ::send(c.fd, c.out.data() + c.sent, c.out.size() - c.sent, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno == EAGAIN) return;
    if (n <= 0) {
      ::close(c.fd);
      c.fd = -1;
      return;
    }
    c.sent += static_cast<size_t>(n);
  }
  // Answered: end our side, and read (and drop) until the client closes, so that its unread bytes do not turn
  // our close into a reset that could cut the answer short. At most a second.
  ::shutdown(c.fd, SHUT_WR);
  c.state = State::closing;
  c.deadline = Clock::now() + std::chrono::seconds(1);
}

void HttpFront::close_connection(std::uint64_t id) {
  const auto it = connections_.find(id);
  if (it == connections_.end() || it->second.fd < 0) return;
  ::close(it->second.fd);
  it->second.fd = -1;
}

void HttpFront::worker_loop() {
  for (;;) {
    Job job;
    {
      std::unique_lock lock(mutex_);
      jobs_ready_.wait(lock, [&] { return stopping_ || !jobs_.empty(); });
      if (stopping_) return;
      job = std::move(jobs_.front());
      jobs_.pop_front();
    }
    MemoryStream stream(job.request, job.client);
    try {
      process_(stream, false);
    } catch (...) {
      // cpp-httplib answers a handler's exception itself; anything else leaves an empty answer: closed.
    }
    std::lock_guard lock(mutex_);
    done_.emplace_back(job.id, stream.take());
    ++stats_.answered;
    wake();
  }
}

void HttpFront::run_stream(std::uint64_t serial, int fd, const std::string& request) {
  std::string client;
  {
    std::lock_guard lock(mutex_);
    client = stream_fds_.at(fd);
  }
  {
    StreamSocket stream(fd, request, client, options_.write_timeout);
    try {
      process_(stream, true);
    } catch (...) {
    }
  }
  std::lock_guard lock(mutex_);
  ::shutdown(fd, SHUT_RDWR);
  ::close(fd);
  stream_fds_.erase(fd);
  finished_streams_.push_back(serial);  // joined by the poll thread
  wake();
}

}  // namespace hh::live
