// SPDX-License-Identifier: MIT
#pragma once
// The IPv4 address a listening server binds, resolved once: the simulated cage (`harness sim --listen`) and the
// live view (`harness run --live`) both refuse a non-loopback address unless the user says --bind-any, and the
// check must be made on the address the name resolves to (a name such as "127.evil.example" may resolve
// anywhere), which is then the address bound.
#include <string>

#include <netinet/in.h>

namespace hh {

struct Ipv4Address {
  sockaddr_in address{};                // port included
  std::string text;                     // dotted quad, e.g. "127.0.0.1"
  [[nodiscard]] bool loopback() const;  // in 127.0.0.0/8
};

// The first IPv4 address the resolver gives for host (AI_PASSIVE: an empty host is any address) with the port;
// throws std::runtime_error naming the host when it does not resolve.
[[nodiscard]] Ipv4Address resolve_ipv4(const std::string& host, int port);

}  // namespace hh
