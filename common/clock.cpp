// SPDX-License-Identifier: MIT
#include "common/clock.hpp"

#include <algorithm>
#include <chrono>
#include <thread>

#include "common/stop_signal.hpp"

namespace hh {

double SteadyClock::now_s() const {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

void SteadyClock::sleep_s(double dt_s) { (void)stop_signal::wait_for_s(dt_s); }

void SteadyClock::sleep_through_s(double dt_s) {
  // In chunks of at most an hour: std::chrono converts a huge double to an overflowed (negative) count, and
  // sleep_for would then return at once. sleep_for itself resumes after EINTR, which is what this wait wants.
  const double end = now_s() + dt_s;
  for (double left = dt_s; left > 0; left = end - now_s())
    std::this_thread::sleep_for(std::chrono::duration<double>(std::min(left, 3600.0)));
}

void VirtualClock::advance_s(double dt_s) {
  if (!(dt_s > 0)) return;
  double t = now_s_.load(std::memory_order_relaxed);
  while (!now_s_.compare_exchange_weak(t, t + dt_s, std::memory_order_acq_rel)) {
  }
}

}  // namespace hh
