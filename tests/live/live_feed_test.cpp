// SPDX-License-Identifier: MIT
// The bounded buffer between the campaign and the live view's server threads.
#include "live/live_feed.hpp"

#include <chrono>
#include <thread>

#include <catch2/catch.hpp>

using namespace hh::live;
using namespace std::chrono_literals;

TEST_CASE("LiveFeed keeps the newest events up to its capacity and numbers them", "[live][feed]") {
  LiveFeed feed(4);
  for (int i = 1; i <= 10; ++i) feed.publish("progress", "{\"done\":" + std::to_string(i) + "}");
  CHECK(feed.size() == 4);
  CHECK(feed.last_id() == 10);
  CHECK(feed.oldest_id() == 7);
  const auto b = feed.read_after(0, 100, 0ms);
  CHECK(b.gap);  // 1..6 were dropped
  REQUIRE(b.events.size() == 4);
  CHECK(b.events.front()->id == 7);
  CHECK(b.events.back()->data == "{\"done\":10}");
  const auto c = feed.read_after(8, 1, 0ms);
  CHECK_FALSE(c.gap);
  REQUIRE(c.events.size() == 1);
  CHECK(c.events[0]->id == 9);
  CHECK_FALSE(c.closed);
}

TEST_CASE("LiveFeed keeps sticky events and the latest of each type after the ring has moved on", "[live][feed]") {
  LiveFeed feed(2);
  feed.publish("plan", "{\"planned\":3}", true);
  for (int i = 0; i < 5; ++i) feed.publish("setpoint", "{\"index\":" + std::to_string(i) + "}");
  const auto sticky = feed.sticky();
  REQUIRE(sticky.size() == 1);
  CHECK(sticky[0]->id == 1);
  CHECK(sticky[0]->type == "plan");
  CHECK(feed.state_json() == "{\"plan\":{\"planned\":3},\"setpoint\":{\"index\":4}}");
}

TEST_CASE("LiveFeed readers wait for the next event, and a closed feed ends them", "[live][feed]") {
  LiveFeed feed;
  const auto t0 = std::chrono::steady_clock::now();
  CHECK(feed.read_after(0, 10, 50ms).events.empty());  // nothing yet: waits out the timeout
  CHECK(std::chrono::steady_clock::now() - t0 >= 45ms);
  std::thread publisher([&] {
    std::this_thread::sleep_for(30ms);
    feed.publish("warning", "{}");
  });
  const auto b = feed.read_after(0, 10, 5000ms);  // woken by the publish, long before the timeout
  publisher.join();
  REQUIRE(b.events.size() == 1);
  CHECK(std::chrono::steady_clock::now() - t0 < 4000ms);
  feed.close();
  feed.publish("late", "{}");  // after close: dropped
  CHECK(feed.last_id() == 1);
  CHECK(feed.read_after(1, 10, 5000ms).closed);
  CHECK_FALSE(feed.read_after(0, 0, 0ms).closed);  // one event still unread
}

TEST_CASE("LiveFeed waits for registered readers to deliver the last event, at most the timeout", "[live][feed]") {
  LiveFeed feed;
  feed.publish("status", "{}", true);
  CHECK(feed.wait_delivered(0ms));  // no readers
  const int r = feed.add_reader();
  CHECK_FALSE(feed.wait_delivered(20ms));
  std::thread reader([&] {
    std::this_thread::sleep_for(20ms);
    feed.reader_delivered(r, 1);
  });
  CHECK(feed.wait_delivered(5000ms));
  reader.join();
  feed.publish("more", "{}");
  CHECK_FALSE(feed.wait_delivered(0ms));
  feed.remove_reader(r);  // a reader that went away does not hold the exit
  CHECK(feed.wait_delivered(0ms));
}

TEST_CASE("LiveFeed publishing is not held up by a reader that never reads", "[live][feed]") {
  LiveFeed feed(64);
  (void)feed.add_reader();  // registered, never reads or delivers
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 100000; ++i) feed.publish("setpoint", std::string(200, 'x'));
  // 100000 publishes into a full ring: each only swaps pointers under the lock.
  CHECK(std::chrono::steady_clock::now() - t0 < 5s);
  CHECK(feed.size() == 64);
  CHECK(feed.last_id() == 100000);
}
