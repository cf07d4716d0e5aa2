// SPDX-License-Identifier: MIT
#include "reports/events_section.hpp"

#include <algorithm>
#include <map>

#include <fmt/format.h>

#include "common/html_escape.hpp"
#include "reports/svg_plot.hpp"

namespace hh::reports {

std::string event_kind(const std::string& message) {
  std::size_t end = 0;
  while (end < message.size()) {
    const auto c = static_cast<unsigned char>(message[end]);
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == ' ' || c == '-')) break;
    ++end;
  }
  std::string kind = message.substr(0, end);
  while (!kind.empty() && (kind.back() == ' ' || kind.back() == '-')) kind.pop_back();
  return kind.empty() ? "(other)" : kind;
}

std::vector<EventKindCount> routine_event_counts(const std::vector<store::EventRecord>& events) {
  std::vector<EventKindCount> out;
  std::map<std::pair<std::string, std::string>, std::size_t> at;
  for (const auto& e : events) {
    if (e.severity != Severity::info) continue;
    const std::string kind = event_kind(e.message);
    const auto [it, inserted] = at.try_emplace({e.source, kind}, out.size());
    if (inserted) out.push_back({e.source, kind, 0, e.utc, e.utc});
    EventKindCount& c = out[it->second];
    ++c.count;
    c.first_utc = std::min(c.first_utc, e.utc);
    c.last_utc = std::max(c.last_utc, e.utc);
  }
  return out;
}

std::vector<store::EventRecord> notable_events(const std::vector<store::EventRecord>& events) {
  std::vector<store::EventRecord> out;
  std::copy_if(events.begin(), events.end(), std::back_inserter(out),
               [](const store::EventRecord& e) { return e.severity != Severity::info; });
  std::stable_sort(out.begin(), out.end(),
                   [](const store::EventRecord& a, const store::EventRecord& b) { return a.utc < b.utc; });
  return out;
}

std::string events_section(const std::vector<store::EventRecord>& events) {
  std::string s = "<section id=\"events\"><h2>Events</h2>";
  if (events.empty()) return s + "<p>No events.</p></section>";
  const auto routine = routine_event_counts(events);
  const auto notable = notable_events(events);
  s += fmt::format(
      "<p>{} events: {} routine (counted below by kind), {} warnings and errors (listed in time "
      "order). Every event is in run.sqlite, table events.</p>",
      events.size(), events.size() - notable.size(), notable.size());
  if (!routine.empty()) {
    s += "<h3>Routine events</h3><div class=\"wide\"><table><thead><tr><th "
         "class=\"l\">Source</th><th class=\"l\">Kind</th><th>Count</th><th class=\"l\">First (UTC)</th><th "
         "class=\"l\">Last (UTC)</th></tr></thead><tbody>";
    for (const auto& c : routine)
      s += fmt::format(
          "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td>{}</td><td class=\"l mono\">{}</td><td class=\"l "
          "mono\">{}</td></tr>",
          html_escape(c.source), html_escape(c.kind), c.count, html_escape(c.first_utc), html_escape(c.last_utc));
    s += "</tbody></table></div>";
  }
  // A storm of retries is still listed in full: each one is a warning someone may need to read.
  constexpr std::size_t kListed = 500;
  if (notable.empty()) {
    s += "<p>No warnings or errors.</p>";
  } else {
    s += "<h3>Warnings and errors</h3><div class=\"wide\"><table><thead><tr><th "
         "class=\"l\">UTC</th><th>Set point</th><th class=\"l\">Severity</th><th class=\"l\">Source</th><th "
         "class=\"l\">Message</th></tr></thead><tbody>";
    for (std::size_t i = 0; i < notable.size() && i < kListed; ++i) {
      const auto& e = notable[i];
      s += fmt::format(
          "<tr class=\"{}\"><td class=\"l mono\">{}</td><td>{}</td><td class=\"l\">{}</td><td class=\"l\">{}</td>"
          "<td class=\"l\">{}</td></tr>",
          e.severity == Severity::error ? "sev-error" : "sev-warning", html_escape(e.utc),
          e.setpoint ? std::to_string(*e.setpoint) : "—", html_escape(to_string(e.severity)), html_escape(e.source),
          html_escape(e.message));
    }
    s += "</tbody></table></div>";
    if (notable.size() > kListed)
      s += fmt::format("<p class=\"muted\">{} more warnings and errors in run.sqlite.</p>", notable.size() - kListed);
  }
  return s + "</section>";
}

}  // namespace hh::reports
