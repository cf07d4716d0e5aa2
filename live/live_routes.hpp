// SPDX-License-Identifier: MIT
#pragma once
// The live view's HTTP interface, installed on a cpp-httplib server (LiveServer's, or the fuzzer's in-memory
// one):
//   GET  /             the page (self-contained: no network; without the buttons when read-only)
//   GET  /events       Server-Sent Events: the sticky events a late browser missed, then the feed as it grows
//                      (Last-Event-ID continues after that id); ends after the run's final status
//   GET  /api/state    the latest event of each type, one JSON object
//   POST /api/pause, /api/resume, /api/abort
//                      the buttons; 403 when read-only, or without the header "X-Harness-Live: control" (which
//                      a cross-site form cannot send); 503 without a run to control
// Every route but /favicon.ico answers only a request that names this server in its Host (a page whose name was
// rebound to 127.0.0.1 sends its own name), comes from no other origin (Origin, when sent, is this server), and
// carries the run's token (X-Harness-Token, or ?token= in the URL the run prints): 403 otherwise.
#include <atomic>
#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "live/httplib.hpp"
#include "live/live_feed.hpp"
#include "runner/campaign_runner.hpp"

namespace hh::live {

// Who may ask. An empty token or host list lets nothing through.
struct LiveAccess {
  std::string token;               // the run's (random_token()): in the printed URL and in the page
  std::vector<std::string> hosts;  // the Host values accepted: "127.0.0.1:8080", "localhost:8080"
  bool any_ipv4_host = false;      // bound to 0.0.0.0: also any IPv4 address with the port
  int port = 0;                    // for any_ipv4_host, and a Host without a port (port 80)
};

// Why a request is refused, or nothing. host, origin: the headers as sent ("" when absent); token: the
// X-Harness-Token header, else the token query parameter.
[[nodiscard]] std::optional<std::string> access_refusal(const LiveAccess& access, const std::string& host,
                                                        const std::string& origin, const std::string& token);
// A token for one run: 128 bits from the kernel's CSPRNG (getrandom(2)), in hex.
[[nodiscard]] std::string random_token();
// The value of `name` in a query string ("a=1&token=ff"), or "".
[[nodiscard]] std::string query_value(const std::string& query, const std::string& name);

struct LiveRoutes {
  LiveFeed& feed;
  runner::RunControl* control = nullptr;
  bool read_only = false;
  int max_streams = 4;                  // of the server's threads, the rest stay free for the page and the buttons
  std::chrono::milliseconds poll{250};  // a stream's longest wait for an event (bounds how long stop() takes)
  std::chrono::milliseconds keepalive{10000};  // an SSE comment when nothing happened for this long
  std::atomic<int> streams{0};
  std::atomic<int> streams_dropped{0};  // streams that ended because a write failed (browser gone or too slow)
  LiveAccess access{};
  // LiveServer: a stream is served only on a thread the server gave it (stream_thread below); an /events request
  // answered anywhere else (every stream thread taken) is told 503 instead of holding that thread.
  bool streams_need_thread = false;
};

// Marks the calling thread as one that may hold an /events stream (see streams_need_thread).
void set_stream_thread(bool on);

// The control header the page sends with every button press.
inline constexpr const char* control_header = "X-Harness-Live";
inline constexpr const char* control_header_value = "control";

void install_routes(httplib::Server& server, LiveRoutes& routes);

// The page as served: read_only removes the buttons; the token goes into its requests.
[[nodiscard]] std::string live_page(bool read_only, const std::string& token);

// One SSE frame ("id: N\nevent: TYPE\ndata: JSON\n\n").
[[nodiscard]] std::string sse_frame(const LiveEvent& e);

}  // namespace hh::live
