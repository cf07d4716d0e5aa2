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
#include <atomic>
#include <chrono>
#include <string>

#include "live/httplib.hpp"
#include "live/live_feed.hpp"
#include "runner/campaign_runner.hpp"

namespace hh::live {

struct LiveRoutes {
  LiveFeed& feed;
  runner::RunControl* control = nullptr;
  bool read_only = false;
  int max_streams = 4;                  // of the server's threads, the rest stay free for the page and the buttons
  std::chrono::milliseconds poll{250};  // a stream's longest wait for an event (bounds how long stop() takes)
  std::chrono::milliseconds keepalive{10000};  // an SSE comment when nothing happened for this long
  std::atomic<int> streams{0};
  std::atomic<int> streams_dropped{0};  // streams that ended because a write failed (browser gone or too slow)
};

// The control header the page sends with every button press.
inline constexpr const char* control_header = "X-Harness-Live";
inline constexpr const char* control_header_value = "control";

void install_routes(httplib::Server& server, LiveRoutes& routes);

// The page as served: read_only removes the buttons.
[[nodiscard]] std::string live_page(bool read_only);

// One SSE frame ("id: N\nevent: TYPE\ndata: JSON\n\n").
[[nodiscard]] std::string sse_frame(const LiveEvent& e);

}  // namespace hh::live
