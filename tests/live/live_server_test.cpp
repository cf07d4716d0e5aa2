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
std::string read_stream(const LiveServer& server, const std::function<bool(const std::string&)>& enough,
                        const httplib::Headers& headers = {}) {
  httplib::Client client("127.0.0.1", server.port());
  client.set_read_timeout(10, 0);
  std::string got;
  const auto t0 = std::chrono::steady_clock::now();
  (void)client.Get(("/events?token=" + server.token()).c_str(), headers, [&](const char* data, std::size_t n) {
    got.append(data, n);
    return !enough(got) && std::chrono::steady_clock::now() - t0 < 10s;
  });
  return got;
}

httplib::Headers with_token(const LiveServer& server, httplib::Headers h = {}) {
  h.emplace("X-Harness-Token", server.token());
  return h;
}

httplib::Result post(const LiveServer& server, const std::string& path, bool with_header = true) {
  httplib::Client client("127.0.0.1", server.port());
  httplib::Headers h = with_token(server);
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
  const std::string got = read_stream(server, [](const std::string& s) { return s.find("flagged") != s.npos; });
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
  const auto r = client.Get("/events", with_token(server, {{"Last-Event-ID", "3"}}));  // returns: the stream ends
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
  const auto r = client.Get(("/?token=" + server.token()).c_str());
  REQUIRE(r);
  CHECK(r->status == 200);
  CHECK_THAT(r->body, Contains("const TOKEN = \"" + server.token() + "\";"));  // what its requests carry
  CHECK(r->get_header_value("Referrer-Policy") == "no-referrer");
  for (const char* id : {"id=\"progress\"", "id=\"eta\"", "id=\"plots\"", "id=\"sphere\"", "id=\"supplies\"",
                         "id=\"fit\"", "id=\"warnings\"", "id=\"pause\"", "id=\"resume\"", "id=\"abort\""})
    CHECK_THAT(r->body, Contains(id));
  CHECK(r->body.find("http://") == std::string::npos);  // nothing fetched from elsewhere
  CHECK(r->body.find("https://") == std::string::npos);
  CHECK(r->body.find("src=") == std::string::npos);
  CHECK_THAT(r->get_header_value("Content-Security-Policy"), Contains("default-src 'none'"));

  const std::string ro = live_page(true, "t");
  CHECK(ro.find("id=\"abort\"") == std::string::npos);
  CHECK(ro.find("id=\"pause\"") == std::string::npos);
  CHECK_THAT(ro, Contains("const READ_ONLY = true;"));
  CHECK_THAT(live_page(false, "t"), Contains("const READ_ONLY = false;"));
}

TEST_CASE("Read-only: every control endpoint answers 403 and nothing is paused or stopped", "[live][server]") {
  stop_signal::reset();
  LiveFeed feed;
  runner::RunControl control;
  LiveServer server(feed, &control, loopback(true));
  for (const char* path : {"/api/pause", "/api/resume", "/api/abort"}) {
    const auto r = post(server, path);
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
  const auto refused = post(server, "/api/pause", false);  // what a cross-site form could send
  REQUIRE(refused);
  CHECK(refused->status == 403);
  CHECK_FALSE(control.pause_requested());
  const auto get = httplib::Client("127.0.0.1", server.port()).Get("/api/abort", with_token(server));
  REQUIRE(get);
  CHECK(get->status == 404);  // GET does nothing
  CHECK_FALSE(stop_signal::requested());

  REQUIRE(post(server, "/api/pause")->status == 200);
  CHECK(control.pause_requested());
  REQUIRE(post(server, "/api/resume")->status == 200);
  CHECK_FALSE(control.pause_requested());
  REQUIRE(post(server, "/api/abort")->status == 200);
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
  std::thread holder([&] { (void)read_stream(server, [](const std::string&) { return false; }); });
  for (int i = 0; i < 200 && server.streams() < 1; ++i) std::this_thread::sleep_for(10ms);
  REQUIRE(server.streams() == 1);
  httplib::Client client("127.0.0.1", server.port());
  const auto second = client.Get("/events", with_token(server));
  REQUIRE(second);
  CHECK(second->status == 503);
  CHECK(client.Get("/", with_token(server))->status == 200);
  feed.close();  // ends the holder's stream
  holder.join();
}

TEST_CASE("Every route needs the run's token, this server's Host and no foreign Origin", "[live][server][access]") {
  stop_signal::reset();
  LiveFeed feed;
  runner::RunControl control;
  LiveServer server(feed, &control, loopback());
  const std::string port = std::to_string(server.port());
  REQUIRE(server.token().size() == 32);  // 128 bits, hex
  CHECK_THAT(server.url(), Contains("http://127.0.0.1:" + port + "/?token=" + server.token()));
  LiveFeed other_feed;
  CHECK(LiveServer(other_feed, nullptr, loopback()).token() != server.token());  // one per run

  httplib::Client client("127.0.0.1", server.port());
  const httplib::Headers control_headers = {{control_header, control_header_value}};
  // A request that got no answer (a stream the server let through, held open until the client's timeout) fails
  // here, named, instead of a null result dereferenced.
  auto get = [&](const std::string& path, const httplib::Headers& h = {}) {
    const auto r = client.Get(path.c_str(), h);
    INFO("GET " << path);
    REQUIRE(r);
    return *r;
  };
  auto pause_with = [&](httplib::Headers h, const std::string& path = "/api/pause") {
    h.emplace(control_header, control_header_value);
    const auto r = client.Post(path.c_str(), h, "", "text/plain");
    REQUIRE(r);
    return *r;
  };
  // No token, a wrong one, one of the right length but wrong: refused, for the page, the data and the buttons.
  CHECK(get("/").status == 403);
  CHECK_THAT(get("/").body, Contains("carries this run's token"));
  CHECK(get("/api/state").status == 403);
  CHECK(get("/events").status == 403);
  CHECK(pause_with({}).status == 403);
  CHECK(pause_with({{"X-Harness-Token", "0123"}}).status == 403);
  std::string wrong = server.token();
  wrong[5] = wrong[5] == 'a' ? 'b' : 'a';
  CHECK(pause_with({{"X-Harness-Token", wrong}}).status == 403);
  CHECK(pause_with({}, "/api/pause?token=" + wrong).status == 403);
  CHECK_FALSE(control.pause_requested());
  // DNS rebinding: a page at evil.example whose name now resolves to 127.0.0.1 sends its own Host (and Origin).
  const auto rebound = pause_with({{"Host", "evil.example:" + port}, {"X-Harness-Token", server.token()}});
  CHECK(rebound.status == 403);
  CHECK_THAT(rebound.body, Contains("evil.example"));
  CHECK(get("/?token=" + server.token(), {{"Host", "evil.example:" + port}}).status == 403);
  CHECK(get("/?token=" + server.token(), {{"Host", "127.0.0.1:1"}}).status == 403);  // another port
  // A foreign Origin, even with the token (a page that learnt it must still be this page).
  CHECK(pause_with({{"Origin", "http://evil.example"}, {"X-Harness-Token", server.token()}}).status == 403);
  CHECK(pause_with({{"Origin", "null"}, {"X-Harness-Token", server.token()}}).status == 403);
  CHECK(pause_with({{"Origin", "http://127.0.0.1:1"}, {"X-Harness-Token", server.token()}}).status == 403);
  CHECK_FALSE(control.pause_requested());
  CHECK_FALSE(stop_signal::requested());
  // The page's own requests: its Host, its Origin, the token; and localhost with the port.
  CHECK(pause_with({{"Origin", "http://127.0.0.1:" + port}, {"X-Harness-Token", server.token()}}).status == 200);
  CHECK(control.pause_requested());
  CHECK(pause_with({{"Host", "localhost:" + port}, {"Origin", "http://localhost:" + port}},
                   "/api/resume?token=" + server.token())
            .status == 200);
  CHECK_FALSE(control.pause_requested());
  CHECK(get("/?token=" + server.token()).status == 200);
  CHECK(get("/api/state", {{"X-Harness-Token", server.token()}}).status == 200);
}

TEST_CASE("Bound to every address (--bind-any): any IPv4 Host with the port, never a name; the token still",
          "[live][server][access]") {
  LiveAccess a;
  a.token = "00112233445566778899aabbccddeeff";
  a.hosts = {"localhost:8080"};
  a.any_ipv4_host = true;
  a.port = 8080;
  CHECK_FALSE(access_refusal(a, "192.168.1.20:8080", "", a.token));
  CHECK_FALSE(access_refusal(a, "127.0.0.1:8080", "http://127.0.0.1:8080", a.token));
  CHECK(access_refusal(a, "192.168.1.20:8080", "", ""));
  CHECK(access_refusal(a, "lab-pc.example:8080", "", a.token));  // a name may be anyone's
  CHECK(access_refusal(a, "192.168.1.20:8081", "", a.token));
  CHECK(access_refusal(a, "192.168.1.20:8080", "http://lab-pc.example:8080", a.token));
  CHECK(access_refusal(a, "", "", a.token));
  LiveAccess none;  // nothing configured: nothing passes
  CHECK(access_refusal(none, "127.0.0.1:8080", "", ""));
  CHECK(query_value("a=1&token=ff&b", "token") == "ff");
  CHECK(query_value("xtoken=ff", "token").empty());
}
