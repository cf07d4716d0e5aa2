// SPDX-License-Identifier: MIT
#include "common/ipv4_address.hpp"

#include <cstdint>
#include <cstring>
#include <stdexcept>

#include <arpa/inet.h>
#include <fmt/format.h>
#include <netdb.h>
#include <sys/socket.h>

namespace hh {

bool Ipv4Address::loopback() const { return (ntohl(address.sin_addr.s_addr) >> 24) == 127; }

Ipv4Address resolve_ipv4(const std::string& host, int port) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* found = nullptr;
  const std::string service = std::to_string(port);
  if (getaddrinfo(host.empty() ? nullptr : host.c_str(), service.c_str(), &hints, &found) != 0 || !found)
    throw std::runtime_error(fmt::format("cannot resolve '{}'", host));
  Ipv4Address a;
  std::memcpy(&a.address, found->ai_addr, sizeof a.address);
  freeaddrinfo(found);
  char text[INET_ADDRSTRLEN] = "?";
  inet_ntop(AF_INET, &a.address.sin_addr, text, sizeof text);
  a.text = text;
  return a;
}

}  // namespace hh
