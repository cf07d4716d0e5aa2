// SPDX-License-Identifier: MIT
// The stop request: which signals make one, and that every real-time wait wakes on it.
#include "common/stop_signal.hpp"

#include <chrono>
#include <csignal>
#include <thread>

#include <catch2/catch.hpp>
#include <pthread.h>

#include "common/clock.hpp"

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Runs wait() while another thread requests a stop after delay_s; returns how long wait() took.
template <class Wait>
double time_with_stop_after(double delay_s, Wait&& wait) {
  hh::stop_signal::reset();
  // t0 before the thread starts: its delay then counts from after t0, so `took` is never shorter than it (t0
  // taken after the thread started came up to 12 ms late on a loaded machine: took 0.0877 s for a 0.1 s delay).
  const auto t0 = std::chrono::steady_clock::now();
  std::thread operator_([delay_s] {
    std::this_thread::sleep_for(std::chrono::duration<double>(delay_s));
    hh::stop_signal::request(SIGINT);
  });
  wait();
  const double took = seconds_since(t0);
  operator_.join();
  hh::stop_signal::reset();
  return took;
}

}  // namespace

TEST_CASE("a stop request ends a long real-time wait at once", "[common][stop]") {
  hh::SteadyClock clock;
  // A 30 s settle used to sleep its whole time with the coils on.
  const double took = time_with_stop_after(0.1, [&] { clock.sleep_s(30); });
  CHECK(took >= 0.09);
  CHECK(took < 2.0);
  // A stop already requested: no wait at all.
  hh::stop_signal::request(SIGTERM);
  const auto t0 = std::chrono::steady_clock::now();
  CHECK_FALSE(hh::stop_signal::wait_for_s(10));
  CHECK(seconds_since(t0) < 0.5);
  hh::stop_signal::reset();
  // Without a stop the wait lasts its time.
  const auto t1 = std::chrono::steady_clock::now();
  CHECK(hh::stop_signal::wait_for_s(0.05));
  CHECK(seconds_since(t1) >= 0.05);
}

TEST_CASE("a huge wait neither overflows nor returns early", "[common][stop]") {
  hh::SteadyClock clock;
  // 1e300 s as std::chrono::nanoseconds overflows: sleep_for returned at once.
  const double took = time_with_stop_after(0.1, [&] { clock.sleep_s(1e300); });
  CHECK(took >= 0.09);
  CHECK(took < 2.0);
}

TEST_CASE("sleep_through_s lasts its full time whatever arrives", "[common][stop]") {
  hh::SteadyClock clock;
  const double took = time_with_stop_after(0.05, [&] { clock.sleep_through_s(0.3); });
  CHECK(took >= 0.3);
}

TEST_CASE("SIGINT, SIGTERM and SIGHUP are stop requests, SIGPIPE is ignored", "[common][stop][signal]") {
  hh::stop_signal::install();
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
    hh::stop_signal::reset();
    INFO("signal " << sig);
    std::raise(sig);  // before: SIGHUP ended the process with the default action
    CHECK(hh::stop_signal::requested());
    CHECK(hh::stop_signal::signal_number() == sig);
  }
  hh::stop_signal::reset();
  std::raise(SIGPIPE);
  CHECK_FALSE(hh::stop_signal::requested());
  // A signal delivered to another thread still wakes this one's wait (the self-pipe, not EINTR).
  hh::SteadyClock clock;
  const auto t0 = std::chrono::steady_clock::now();
  std::thread other([] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    pthread_kill(pthread_self(), SIGTERM);
  });
  clock.sleep_s(30);
  other.join();
  CHECK(hh::stop_signal::signal_number() == SIGTERM);
  CHECK(seconds_since(t0) < 2.0);
  hh::stop_signal::reset();
}
