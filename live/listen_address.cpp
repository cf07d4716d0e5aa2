// SPDX-License-Identifier: MIT
#include "live/listen_address.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "common/errors.hpp"
#include "common/ipv4_address.hpp"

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
  Ipv4Address ip;
  try {
    ip = resolve_ipv4(address.host, address.port);
  } catch (const std::runtime_error& e) {
    throw InputError(fmt::format("--live: {}", e.what()));
  }
  if (!bind_any && !ip.loopback())
    throw InputError(fmt::format("--live: '{}' resolves to {}, not a loopback address (--bind-any to mean it)",
                                 address.host, ip.text));
  address.resolved_ip = ip.text;
}

}  // namespace hh::live
