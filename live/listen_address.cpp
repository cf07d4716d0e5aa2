// SPDX-License-Identifier: MIT
#include "live/listen_address.hpp"

#include <cstdint>
#include <stdexcept>

#include <arpa/inet.h>
#include <fmt/format.h>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include "common/errors.hpp"

namespace hh::live {
namespace {

bool looks_loopback(const std::string& host) { return host == "localhost" || host.starts_with("127."); }

int parse_port(const std::string& text, const std::string& whole) {
  std::size_t used = 0;
  int port = -1;
  try {
    port = std::stoi(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (text.empty() || used != text.size() || port < 0 || port > 65535)
    throw InputError(fmt::format("--live '{}': the port must be a number in [0, 65535] (0: any free port)", whole));
  return port;
}

}  // namespace

ListenAddress parse_listen_address(const std::string& text, bool bind_any) {
  ListenAddress a;
  const auto colon = text.rfind(':');
  if (colon == std::string::npos) {
    a.port = parse_port(text, text);
  } else {
    a.host = text.substr(0, colon);
    if (a.host.empty())
      throw InputError(fmt::format("--live '{}': expected [HOST:]PORT, e.g. 8080 or 127.0.0.1:8080", text));
    a.port = parse_port(text.substr(colon + 1), text);
  }
  if (!looks_loopback(a.host) && !bind_any)
    throw InputError(
        fmt::format("--live '{}': not a loopback address; the live view shows the run to anyone who connects and "
                    "its buttons pause and abort it, so pass --bind-any to mean it",
                    text));
  return a;
}

void resolve_listen_address(ListenAddress& address, bool bind_any) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* found = nullptr;
  if (getaddrinfo(address.host.c_str(), nullptr, &hints, &found) != 0 || !found)
    throw InputError(fmt::format("--live: cannot resolve '{}'", address.host));
  const auto* in = reinterpret_cast<const sockaddr_in*>(found->ai_addr);
  const std::uint32_t ip = ntohl(in->sin_addr.s_addr);
  char text[INET_ADDRSTRLEN] = "?";
  inet_ntop(AF_INET, &in->sin_addr, text, sizeof text);
  freeaddrinfo(found);
  if (!bind_any && (ip >> 24) != 127)
    throw InputError(fmt::format("--live: '{}' resolves to {}, not a loopback address (--bind-any to mean it)",
                                 address.host, text));
  address.resolved_ip = text;
}

}  // namespace hh::live
