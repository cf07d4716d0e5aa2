// SPDX-License-Identifier: MIT
// The live view's server without a browser: the page, the SSE stream's content, the control endpoints and
// their refusals, and where it agrees to listen.
#include "live/live_server.hpp"

#include <chrono>
#include <string>
#include <thread>

#include <catch2/catch.hpp>

#include "common/errors.hpp"
#include "common/stop_signal.hpp"
#include "live/httplib.hpp"
#include "live/listen_address.hpp"
#include "live/live_feed.hpp"
#include "live/live_routes.hpp"

using namespace hh;
using namespace hh::live;
using namespace std::chrono_literals;
using Catch::Matchers::Contains;

namespace {

LiveServerOptions loopback(bool read_only = false) {
  LiveServerOptions o;
  o.address = parse_listen_address("127.0.0.1:0", false);
  o.read_only = read_only;
  return o;
}

// Reads /events until `enough` says so (or 10 s pass); returns what arrived.
std::string read_stream(int port, const std::function<bool(const std::string&)>& enough,
                        const httplib::Headers& headers = {}) {
  httplib::Client client("127.0.0.1", port);
  client.set_read_timeout(10, 0);
  std::string got;
  const auto t0 = std::chrono::steady_clock::now();
  (void)client.Get("/events", headers, [&](const char* data, std::size_t n) {
    got.append(data, n);
    return !enough(got) && std::chrono::steady_clock::now() - t0 < 10s;
  });
  return got;
}

httplib::Result post(int port, const std::string& path, bool with_header = true) {
  httplib::Client client("127.0.0.1", port);
  httplib::Headers h;
  if (with_header) h.emplace(control_header, control_header_value);
  return client.Post(path.c_str(), h, "", "text/plain");
}

}  // namespace

TEST_CASE("The SSE stream sends the sticky events, then each event as id, event and one JSON data line",
          "[live][server]") {
  LiveFeed feed(3);
  feed.publish("plan", R"({"planned":5})", true);
  for (int i = 0; i < 4; ++i)
    feed.publish("setpoint", "{\"index\":" + std::to_string(i) + "}");  // plan leaves the ring
  LiveServer server(feed, nullptr, loopback());
  // The warning once the stream has written what the ring held (ids 3-5): published earlier, it would push id 3
  // out of the ring of 3 (a fixed 100 ms was too short under ThreadSanitizer).
  std::thread later([&] {
    for (int i = 0; i < 1000 && feed.readers() == 0; ++i) std::this_thread::sleep_for(10ms);
    (void)feed.wait_delivered(10000ms);
    feed.publish("warning", R"({"message":"sensor rm3100: 2 of its samples flagged"})");
  });
  const std::string got =
      read_stream(server.port(), [](const std::string& s) { return s.find("flagged") != s.npos; });
  later.join();
  CHECK_THAT(got, Contains("retry: 2000\n\n"));
  CHECK_THAT(got, Contains("id: 1\nevent: plan\ndata: {\"planned\":5}\n\n"));
  CHECK_THAT(got, Contains("id: 3\nevent: setpoint\ndata: {\"index\":1}\n\n"));
  CHECK_THAT(got, Contains("id: 5\nevent: setpoint\ndata: {\"index\":3}\n\n"));
  CHECK(got.find("event: setpoint\ndata: {\"index\":0}") == std::string::npos);  // dropped from the ring of 3
  CHECK_THAT(got, Contains("id: 6\nevent: warning\n"));
  CHECK(got.find("id: 1\n") < got.find("id: 3\n"));
}

TEST_CASE("The SSE stream continues after Last-Event-ID and ends after the feed is closed", "[live][server]") {
  LiveFeed feed;
  for (int i = 0; i < 5; ++i) feed.publish("progress", "{\"done\":" + std::to_string(i) + "}", i == 0);
  feed.close();
  LiveServer server(feed, nullptr, loopback());
  httplib::Client client("127.0.0.1", server.port());
  client.set_read_timeout(5, 0);
  const auto r = client.Get("/events", {{"Last-Event-ID", "3"}});  // returns: the stream ends
  REQUIRE(r);
  CHECK(r->status == 200);
  CHECK(r->get_header_value("Content-Type") == "text/event-stream");
  CHECK(r->body == "id: 4\nevent: progress\ndata: {\"done\":3}\n\nid: 5\nevent: progress\ndata: {\"done\":4}\n\n");
}

TEST_CASE("The page is self-contained and carries the buttons unless read-only", "[live][server]") {
  LiveFeed feed;
  runner::RunControl control;
  LiveServer server(feed, &control, loopback());
  httplib::Client client("127.0.0.1", server.port());
  const auto r = client.Get("/");
  REQUIRE(r);
  CHECK(r->status == 200);
  for (const char* id : {"id=\"progress\"", "id=\"eta\"", "id=\"plots\"", "id=\"sphere\"", "id=\"supplies\"",
                         "id=\"fit\"", "id=\"warnings\"", "id=\"pause\"", "id=\"resume\"", "id=\"abort\""})
    CHECK_THAT(r->body, Contains(id));
  CHECK(r->body.find("http://") == std::string::npos);  // nothing fetched from elsewhere
  CHECK(r->body.find("https://") == std::string::npos);
  CHECK(r->body.find("src=") == std::string::npos);
  CHECK_THAT(r->get_header_value("Content-Security-Policy"), Contains("default-src 'none'"));

  const std::string ro = live_page(true);
  CHECK(ro.find("id=\"abort\"") == std::string::npos);
  CHECK(ro.find("id=\"pause\"") == std::string::npos);
  CHECK_THAT(ro, Contains("const READ_ONLY = true;"));
  CHECK_THAT(live_page(false), Contains("const READ_ONLY = false;"));
}

TEST_CASE("Read-only: every control endpoint answers 403 and nothing is paused or stopped", "[live][server]") {
  stop_signal::reset();
  LiveFeed feed;
  runner::RunControl control;
  LiveServer server(feed, &control, loopback(true));
  for (const char* path : {"/api/pause", "/api/resume", "/api/abort"}) {
    const auto r = post(server.port(), path);
    REQUIRE(r);
    CHECK(r->status == 403);
    CHECK_THAT(r->body, Contains("read-only"));
  }
  CHECK_FALSE(control.pause_requested());
  CHECK_FALSE(stop_signal::requested());
}

TEST_CASE("Control: Pause and Resume set the run control, Abort is the stop of SIGINT; no header, no control",
          "[live][server]") {
  stop_signal::reset();
  LiveFeed feed;
  runner::RunControl control;
  LiveServer server(feed, &control, loopback());
  const auto refused = post(server.port(), "/api/pause", false);  // what a cross-site form could send
  REQUIRE(refused);
  CHECK(refused->status == 403);
  CHECK_FALSE(control.pause_requested());
  const auto get = httplib::Client("127.0.0.1", server.port()).Get("/api/abort");
  REQUIRE(get);
  CHECK(get->status == 404);  // GET does nothing
  CHECK_FALSE(stop_signal::requested());

  REQUIRE(post(server.port(), "/api/pause")->status == 200);
  CHECK(control.pause_requested());
  REQUIRE(post(server.port(), "/api/resume")->status == 200);
  CHECK_FALSE(control.pause_requested());
  REQUIRE(post(server.port(), "/api/abort")->status == 200);
  CHECK(stop_signal::requested());
  CHECK(stop_signal::signal_number() == SIGINT);
  stop_signal::reset();
  CHECK_THAT(feed.state_json(), Contains(R"("control":{"action":"abort"})"));
}

TEST_CASE("Listening: loopback only without --bind-any, on the text and on the resolved address", "[live][server]") {
  CHECK(parse_listen_address("8080", false).host == "127.0.0.1");
  CHECK(parse_listen_address("8080", false).port == 8080);
  CHECK(parse_listen_address("localhost:0", false).host == "localhost");
  CHECK_THROWS_WITH(parse_listen_address("0.0.0.0:8080", false), Contains("not a loopback address"));
  CHECK_THROWS_WITH(parse_listen_address("192.168.1.4:8080", false), Contains("--bind-any"));
  CHECK(parse_listen_address("0.0.0.0:8080", true).host == "0.0.0.0");
  for (const char* bad : {"", "x", "127.0.0.1:", "127.0.0.1:65536", ":80", "127.0.0.1:-1", "127.0.0.1:80x"})
    CHECK_THROWS_AS(parse_listen_address(bad, false), InputError);

  ListenAddress any{"0.0.0.0", 0, ""};
  CHECK_THROWS_WITH(resolve_listen_address(any, false), Contains("resolves to 0.0.0.0, not a loopback address"));
  LiveFeed feed;
  LiveServerOptions o;
  o.address = any;
  CHECK_THROWS_AS(LiveServer(feed, nullptr, o), InputError);  // the server checks too
  resolve_listen_address(any, true);
  CHECK(any.resolved_ip == "0.0.0.0");
}

TEST_CASE("A port in use is a clear hh::InputError (no SO_REUSEPORT sharing)", "[live][server]") {
  LiveFeed feed;
  LiveServer first(feed, nullptr, loopback());
  LiveServerOptions o = loopback();
  o.address.port = first.port();
  CHECK_THROWS_WITH(LiveServer(feed, nullptr, o),
                    Contains("cannot listen there") && Contains(std::to_string(first.port())));
}

TEST_CASE("No more streams than max_streams: the page and the buttons keep their threads", "[live][server]") {
  LiveFeed feed;
  LiveServerOptions o = loopback();
  o.max_streams = 1;
  LiveServer server(feed, nullptr, o);
  std::thread holder([&] { (void)read_stream(server.port(), [](const std::string&) { return false; }); });
  for (int i = 0; i < 200 && server.streams() < 1; ++i) std::this_thread::sleep_for(10ms);
  REQUIRE(server.streams() == 1);
  httplib::Client client("127.0.0.1", server.port());
  const auto second = client.Get("/events");
  REQUIRE(second);
  CHECK(second->status == 503);
  CHECK(client.Get("/")->status == 200);
  feed.close();  // ends the holder's stream
  holder.join();
}
