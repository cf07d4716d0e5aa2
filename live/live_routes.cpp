// SPDX-License-Identifier: MIT
#include "live/live_routes.hpp"

#include <memory>

#include <nlohmann/json.hpp>

namespace hh::live {

extern const char* const live_page_html;  // live_page.cpp, generated from page.html

namespace {

void json_reply(httplib::Response& res, int status, const nlohmann::json& body) {
  res.status = status;
  res.set_content(body.dump(), "application/json");
}

// A stream's state across the calls cpp-httplib makes to its content provider.
struct Stream {
  int reader = 0;
  std::uint64_t after = 0;
  bool started = false;
  std::chrono::steady_clock::time_point last_write = std::chrono::steady_clock::now();
};

void serve_events(LiveRoutes& r, const httplib::Request& req, httplib::Response& res) {
  if (r.streams.fetch_add(1) >= r.max_streams) {
    r.streams.fetch_sub(1);
    json_reply(res, 503, {{"error", "too many live streams open"}});
    return;
  }
  auto st = std::make_shared<Stream>();
  st->reader = r.feed.add_reader();
  if (req.has_header("Last-Event-ID")) {
    try {
      st->after = std::stoull(req.get_header_value("Last-Event-ID"));
      st->started = true;  // a reconnecting browser has the sticky events already
    } catch (const std::exception&) {
      st->after = 0;
    }
  }
  res.set_header("Cache-Control", "no-cache");
  res.set_header("X-Accel-Buffering", "no");
  res.set_chunked_content_provider(
      "text/event-stream",
      [&r, st](std::size_t, httplib::DataSink& sink) {
        std::string out;
        if (!st->started) {
          st->started = true;
          out += "retry: 2000\n\n";
          // What dropped out of the ring but a late browser still needs first: the plan, the final status.
          const std::uint64_t oldest = r.feed.oldest_id();
          for (const auto& e : r.feed.sticky())
            if (e->id < oldest) out += sse_frame(*e);
        }
        const LiveFeed::Batch b = r.feed.read_after(st->after, 256, r.poll);
        if (b.gap && st->after > 0) out += "event: gap\ndata: {}\n\n";
        for (const auto& e : b.events) {
          out += sse_frame(*e);
          st->after = e->id;
        }
        const auto now = std::chrono::steady_clock::now();
        if (out.empty() && now - st->last_write >= r.keepalive) out = ": keepalive\n\n";
        if (!out.empty()) {
          if (!sink.write(out.data(), out.size())) {
            r.streams_dropped.fetch_add(1);
            return false;  // the browser went away or stopped reading: this thread is free again
          }
          st->last_write = now;
        }
        r.feed.reader_delivered(st->reader, st->after);
        if (b.closed) sink.done();
        return true;
      },
      [&r, st](bool) {
        r.feed.remove_reader(st->reader);
        r.streams.fetch_sub(1);
      });
}

void control(LiveRoutes& r, const httplib::Request& req, httplib::Response& res, const std::string& action) {
  if (r.read_only) return json_reply(res, 403, {{"error", "the live view is read-only (--live-read-only)"}});
  if (req.get_header_value(control_header) != control_header_value)
    return json_reply(res, 403,
                      {{"error", std::string("a control request needs the header ") + control_header + ": " +
                                     control_header_value}});
  if (!r.control) return json_reply(res, 503, {{"error", "no run to control"}});
  if (action == "pause") {
    r.control->pause();
  } else if (action == "resume") {
    r.control->resume();
  } else {
    runner::RunControl::abort();  // the stop of SIGINT: interrupted, resumable, exit 130
  }
  r.feed.publish("control", nlohmann::json({{"action", action}}).dump());
  json_reply(res, 200, {{"ok", true}, {"action", action}});
}

}  // namespace

std::string sse_frame(const LiveEvent& e) {
  // data is one JSON line (nlohmann::json::dump without indentation escapes every newline).
  return "id: " + std::to_string(e.id) + "\nevent: " + e.type + "\ndata: " + e.data + "\n\n";
}

std::string live_page(bool read_only) {
  std::string page = live_page_html;
  const std::string begin = "<!--controls-->", end = "<!--/controls-->";
  const auto b = page.find(begin), e = page.find(end);
  if (read_only && b != std::string::npos && e != std::string::npos && e > b) page.erase(b, e + end.size() - b);
  const std::string flag = "__READ_ONLY__";
  if (const auto f = page.find(flag); f != std::string::npos)
    page.replace(f, flag.size(), read_only ? "true" : "false");
  return page;
}

void install_routes(httplib::Server& server, LiveRoutes& r) {
  server.Get("/", [&r](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    // Everything inline, nothing fetched from elsewhere: the page works in a lab without network.
    res.set_header("Content-Security-Policy",
                   "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; connect-src 'self'; "
                   "img-src 'self'");
    res.set_content(live_page(r.read_only), "text/html; charset=utf-8");
  });
  // Browsers ask for it; an empty answer, not a 404 in their console.
  server.Get("/favicon.ico", [](const httplib::Request&, httplib::Response& res) { res.status = 204; });
  server.Get("/events", [&r](const httplib::Request& req, httplib::Response& res) { serve_events(r, req, res); });
  server.Get("/api/state", [&r](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(r.feed.state_json(), "application/json");
  });
  for (const char* action : {"pause", "resume", "abort"})
    server.Post(std::string("/api/") + action,
                [&r, a = std::string(action)](const httplib::Request& req, httplib::Response& res) {
                  control(r, req, res, a);
                });
}

}  // namespace hh::live
