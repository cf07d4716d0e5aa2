// SPDX-License-Identifier: MIT
#pragma once
// `--live [HOST:]PORT`: where the live view listens. Loopback unless the user passes --bind-any, checked twice
// as `harness sim` does: on the text (a clear refusal naming the option) and on the address the name resolves
// to (a name such as "127.evil.example" may resolve anywhere), which is the address then bound.
#include <string>

namespace hh::live {

struct ListenAddress {
  std::string host = "127.0.0.1";
  int port = 0;             // 0: any free port
  std::string resolved_ip;  // after resolve_listen_address: the IPv4 address that is bound
};

// "8080", "127.0.0.1:8080", "localhost:0". hh::InputError naming the option and the value otherwise, and for a
// host that is not loopback without bind_any.
[[nodiscard]] ListenAddress parse_listen_address(const std::string& text, bool bind_any);

// Resolves the host (IPv4, the first address the resolver gives) and refuses one outside 127.0.0.0/8 without
// bind_any (hh::InputError naming the address it resolved to).
void resolve_listen_address(ListenAddress& address, bool bind_any);

}  // namespace hh::live
