// SPDX-License-Identifier: MIT
#pragma once
// The report's events section (id "events"): routine events (severity info) counted per source and kind, with
// the first and last time each was seen; warnings and errors listed one by one in time order.
#include <string>
#include <vector>

#include "store/records.hpp"

namespace hh::reports {

struct EventKindCount {
  std::string source;
  std::string kind;  // the message's leading words (event_kind)
  std::size_t count = 0;
  std::string first_utc, last_utc;
};

// The kind of a routine event: its message up to the first character that is not a letter, a space or a
// hyphen, trimmed ("polarity + -> -" is "polarity", "run started: 733 set points" is "run started").
[[nodiscard]] std::string event_kind(const std::string& message);

// Info events grouped by (source, kind), in order of first appearance.
[[nodiscard]] std::vector<EventKindCount> routine_event_counts(const std::vector<store::EventRecord>& events);

// Warnings and errors (every severity but info), stably sorted by UTC time.
[[nodiscard]] std::vector<store::EventRecord> notable_events(const std::vector<store::EventRecord>& events);

[[nodiscard]] std::string events_section(const std::vector<store::EventRecord>& events);

}  // namespace hh::reports
