// SPDX-License-Identifier: MIT
#pragma once
// What the cage reports while it works: retries, reconnects, settle timeouts, faults, warnings. The campaign
// runner records every event; the CLI prints them. Events are information, never control flow: a failure that
// stops the cage is also thrown (after the safe stop).
#include <functional>
#include <string>
#include <string_view>

namespace hh::cage {

enum class EventKind {
  info,       // a state change worth recording (polarity switched, safe stop done)
  warning,    // something unexpected that the cage handled (supply found energised at start)
  retry,      // a Modbus transaction failed and is being retried
  reconnect,  // the link to a bus was re-opened
  timeout,    // a set point did not settle in time
  fault,      // a device failed (trip, exception reply, silence); a safe stop follows
};

[[nodiscard]] std::string_view to_string(EventKind kind);

struct CageEvent {
  double time_s = 0;  // Clock time
  EventKind kind = EventKind::info;
  std::string source;  // "x", "y", "z", a relay board name, a bus ("tcp:127.0.0.1:1502"), or "cage"
  std::string message;
  // The same text is thrown right after (the safe stop's failure): a printer may leave it to whoever reports
  // the error, so the operator reads it once. A record keeps it.
  bool thrown = false;
};

using EventSink = std::function<void(const CageEvent&)>;

}  // namespace hh::cage
