// SPDX-License-Identifier: MIT
// libFuzzer target: the simulated cage's Modbus/TCP server (a network server: `harness sim` answers whoever
// connects). Each input is sent as the byte stream of one client connection to a SimulatedCage serving on
// loopback — libmodbus framing, the register maps of the Riden, HM310P and relay-board models, the physics
// behind them — and the connection is read until the server closes it.
#include <cstdint>
#include <cstdlib>
#include <memory>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include "cage/sim/default_cage.hpp"
#include "cage/sim/sim_parameters.hpp"
#include "cage/sim/simulated_cage.hpp"
#include "common/clock.hpp"

namespace {

struct Server {
  hh::VirtualClock clock;
  std::unique_ptr<hh::cage::sim::SimulatedCage> cage;
  Server() {
    const hh::cage::CageConfig config = hh::cage::sim::default_cage_config();
    cage = std::make_unique<hh::cage::sim::SimulatedCage>(config, hh::cage::sim::SimParameters{}, clock);
  }
};

void send_all(int fd, const std::uint8_t* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::send(fd, data, size, MSG_NOSIGNAL);
    if (n <= 0) return;
    data += n;
    size -= static_cast<std::size_t>(n);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Server server;
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) std::abort();
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(server.cage->tcp_port()));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) std::abort();
  send_all(fd, data, size);
  ::shutdown(fd, SHUT_WR);
  // Replies until the server closes the connection (it does at the end of the stream). A server that stops
  // answering altogether is a finding: libFuzzer's -timeout reports it.
  std::uint8_t buffer[512];
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 5000) <= 0) std::abort();
    if (::recv(fd, buffer, sizeof buffer, 0) <= 0) break;
  }
  ::close(fd);
  return 0;
}
