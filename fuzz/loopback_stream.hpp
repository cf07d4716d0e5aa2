// SPDX-License-Identifier: MIT
#pragma once
// The client side of fuzz_modbus_server, shared with its regression tests (tests/cage/cage_sim_test.cpp): one
// connection to a server on loopback that sends a byte stream, reads what comes back, and says whether the
// server closed the connection or went quiet. What a plain send-everything-then-poll loop got wrong:
//  - libFuzzer's -timeout is a SIGALRM every timeout / 2 + 1 seconds, and poll() is never restarted after a
//    signal handler (SA_RESTART or not, signal(7)): an EINTR is retried here, not taken for a silent server.
//    Taken for one, it looks like a server that stalls at the first alarm, 6 s into every run, whatever the
//    input (docs/fault-matrix.md, "Fuzzing and sanitizers");
//  - a stream of many requests whose replies outgrow the socket buffers would deadlock a client that writes
//    everything before it reads anything (each side blocked on a full buffer): it reads while it writes.
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <vector>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

namespace hh::fuzz {

enum class StreamEnd {
  closed,   // the server closed (or reset) the connection
  quiet,    // neither a byte nor a close for the quiet limit: a stalled server
  refused,  // no connection
};

struct StreamResult {
  StreamEnd end = StreamEnd::refused;
  std::vector<std::uint8_t> replies;  // every byte the server sent, in order
};

// Connects to 127.0.0.1:port, sends `size` bytes, half-closes, and reads until the server closes; gives up after
// `quiet_limit` without progress (a byte sent or received).
inline StreamResult exchange_stream(int port, const std::uint8_t* data, std::size_t size,
                                    std::chrono::milliseconds quiet_limit) {
  using clock = std::chrono::steady_clock;
  StreamResult result;
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) return result;
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bool connected = ::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0;
  if (!connected && errno != EINPROGRESS && errno != EINTR) {
    ::close(fd);
    return result;
  }
  std::size_t sent = 0;
  bool write_closed = false;
  auto last_progress = clock::now();
  std::uint8_t buffer[4096];
  for (;;) {
    if (connected && sent == size && !write_closed) {
      ::shutdown(fd, SHUT_WR);
      write_closed = true;
    }
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(quiet_limit - (clock::now() - last_progress));
    if (left.count() <= 0) {
      result.end = StreamEnd::quiet;
      break;
    }
    pollfd p{fd, static_cast<short>(POLLIN | (!connected || !write_closed ? POLLOUT : 0)), 0};
    const int ready = ::poll(&p, 1, static_cast<int>(left.count()) + 1);
    if (ready < 0 && errno != EINTR) break;  // refused: poll itself failed
    if (ready <= 0) continue;                // a signal, or the limit (checked above)
    if (!connected) {
      int error = 0;
      socklen_t length = sizeof error;
      ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &error, &length);
      if (error != 0) break;  // refused
      connected = true;
      last_progress = clock::now();
      continue;
    }
    if ((p.revents & POLLOUT) && !write_closed) {
      const ssize_t n = ::send(fd, data + sent, size - sent, MSG_NOSIGNAL);
      if (n > 0) {
        sent += static_cast<std::size_t>(n);
        last_progress = clock::now();
      } else if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
        write_closed = true;  // the server has gone (EPIPE, ECONNRESET): read what it sent before
      }
    }
    if (p.revents & (POLLIN | POLLHUP | POLLERR)) {
      const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
      if (n > 0) {
        result.replies.insert(result.replies.end(), buffer, buffer + n);
        last_progress = clock::now();
      } else if (n == 0 || (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
        result.end = StreamEnd::closed;
        break;
      }
    }
  }
  ::close(fd);
  return result;
}

}  // namespace hh::fuzz
