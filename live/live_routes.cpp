// SPDX-License-Identifier: MIT
#include "live/live_routes.hpp"

#include <cerrno>
#include <memory>
#include <stdexcept>

#include <arpa/inet.h>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <sys/random.h>

#include "common/echo.hpp"
#include "common/html_escape.hpp"

namespace hh::live {

extern const char* const live_page_html;  // live_page.cpp, generated from page.html

namespace {

thread_local bool stream_thread = false;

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

// The token a request carries: the header, else the URL's query parameter.
std::string token_of(const httplib::Request& req) {
  const std::string header = req.get_header_value("X-Harness-Token");
  return header.empty() ? req.get_param_value("token") : header;
}

// Refuses (403) what access_refusal refuses; true when it did.
bool refused(const LiveRoutes& r, const httplib::Request& req, httplib::Response& res, bool html = false) {
  const auto why =
      access_refusal(r.access, req.get_header_value("Host"), req.get_header_value("Origin"), token_of(req));
  if (!why) return false;
  res.status = 403;
  res.set_header("Cache-Control", "no-store");
  if (html)
    res.set_content("<!doctype html><meta charset=\"utf-8\"><title>harness run: live view</title><p>Refused: " +
                        html_escape(*why) +
                        ".</p><p>Open the URL <code>harness run</code> printed: it carries this run's token.</p>",
                    "text/html; charset=utf-8");
  else
    res.set_content(nlohmann::json({{"error", *why}}).dump(), "application/json");
  return true;
}

void serve_events(LiveRoutes& r, const httplib::Request& req, httplib::Response& res) {
  if (refused(r, req, res)) return;
  if (r.streams_need_thread && !stream_thread) {
    json_reply(res, 503, {{"error", "too many live streams open"}});
    return;
  }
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
  if (refused(r, req, res)) return;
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

std::optional<std::string> access_refusal(const LiveAccess& access, const std::string& host,
                                          const std::string& origin, const std::string& token) {
  // Host: a page on another name that was rebound to this address (DNS rebinding) sends its own name.
  const auto host_ok = [&](const std::string& h) {
    for (const auto& allowed : access.hosts)
      if (h == allowed || (access.port == 80 && h + ":80" == allowed)) return true;
    if (!access.any_ipv4_host) return false;
    const auto colon = h.rfind(':');
    const std::string name = colon == std::string::npos ? h : h.substr(0, colon);
    const std::string port = colon == std::string::npos ? "80" : h.substr(colon + 1);
    in_addr ignored{};
    return port == std::to_string(access.port) && inet_pton(AF_INET, name.c_str(), &ignored) == 1;
  };
  if (host.empty()) return std::string("a request without a Host header");
  if (!host_ok(host))
    return fmt::format("Host {} is not this server (a page whose name was pointed at this address?)", echo(host));
  // Origin: sent by browsers with every POST and every script's request; a request from another page's origin
  // is refused even when it carries the other headers.
  if (!origin.empty() && !(origin.starts_with("http://") && host_ok(origin.substr(7))))
    return fmt::format("a request from another origin ({})", echo(origin));
  if (access.token.empty() || token.size() != access.token.size())
    return std::string("no valid token (open the URL harness run printed)");
  unsigned char differ = 0;  // the whole length every time: the comparison takes the same time for any token
  for (std::size_t i = 0; i < token.size(); ++i) differ |= static_cast<unsigned char>(token[i] ^ access.token[i]);
  if (differ) return std::string("no valid token (open the URL harness run printed)");
  return std::nullopt;
}

std::string random_token() {
  unsigned char bytes[16];
  std::size_t got = 0;
  while (got < sizeof bytes) {
    const ssize_t n = getrandom(bytes + got, sizeof bytes - got, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::runtime_error("getrandom failed: no token for the live view");
    got += static_cast<std::size_t>(n);
  }
  std::string hex;
  for (const unsigned char b : bytes) hex += fmt::format("{:02x}", b);
  return hex;
}

std::string query_value(const std::string& query, const std::string& name) {
  for (std::size_t at = 0; at <= query.size();) {
    const auto end = std::min(query.find('&', at), query.size());
    const std::string_view pair = std::string_view(query).substr(at, end - at);
    if (pair.starts_with(name + "=")) return std::string(pair.substr(name.size() + 1));
    at = end + 1;
  }
  return {};
}

void set_stream_thread(bool on) { stream_thread = on; }

std::string sse_frame(const LiveEvent& e) {
  // data is one JSON line (nlohmann::json::dump without indentation escapes every newline).
  return "id: " + std::to_string(e.id) + "\nevent: " + e.type + "\ndata: " + e.data + "\n\n";
}

std::string live_page(bool read_only, const std::string& token) {
  std::string page = live_page_html;
  const std::string begin = "<!--controls-->", end = "<!--/controls-->";
  const auto b = page.find(begin), e = page.find(end);
  if (read_only && b != std::string::npos && e != std::string::npos && e > b) page.erase(b, e + end.size() - b);
  const std::string flag = "__READ_ONLY__";
  if (const auto f = page.find(flag); f != std::string::npos)
    page.replace(f, flag.size(), read_only ? "true" : "false");
  const std::string token_flag = "__TOKEN__";  // hex: nothing to escape in a script string
  if (const auto f = page.find(token_flag); f != std::string::npos) page.replace(f, token_flag.size(), token);
  return page;
}

void install_routes(httplib::Server& server, LiveRoutes& r) {
  server.Get("/", [&r](const httplib::Request& req, httplib::Response& res) {
    if (refused(r, req, res, true)) return;
    res.set_header("Cache-Control", "no-store");
    res.set_header("Referrer-Policy", "no-referrer");  // the token is in the URL
    // Everything inline, nothing fetched from elsewhere: the page works in a lab without network.
    res.set_header("Content-Security-Policy",
                   "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; connect-src 'self'; "
                   "img-src 'self'");
    res.set_content(live_page(r.read_only, r.access.token), "text/html; charset=utf-8");
  });
  // Browsers ask for it; an empty answer, not a 404 in their console.
  server.Get("/favicon.ico", [](const httplib::Request&, httplib::Response& res) { res.status = 204; });
  server.Get("/events", [&r](const httplib::Request& req, httplib::Response& res) { serve_events(r, req, res); });
  server.Get("/api/state", [&r](const httplib::Request& req, httplib::Response& res) {
    if (refused(r, req, res)) return;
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
