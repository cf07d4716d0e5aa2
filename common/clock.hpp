// SPDX-License-Identifier: MIT
#pragma once
// Time sources. Drivers and simulators take a Clock so that a simulated campaign can run in virtual time:
// the same driver code waits for settling and conversion times, but a VirtualClock advances instantly.
//
// Two kinds of wait. sleep_s is a wait for something to happen (a settle, a dwell, the next poll): in real time
// it ends early once a stop is requested (SIGINT/SIGTERM/SIGHUP, common/stop_signal.hpp), so the caller can
// unwind to the safe stop at once; callers check stop_signal after it. sleep_through_s is pacing that protects
// the hardware (the slew limit of a ramp-down, the coils' L/R decay, a supply's minimum query interval) and
// lasts its full time whatever arrives, because the safe stop itself relies on it.
#include <atomic>

namespace hh {

class Clock {
 public:
  virtual ~Clock() = default;
  // Seconds since an arbitrary, fixed origin; monotonic.
  [[nodiscard]] virtual double now_s() const = 0;
  // Waits dt_s seconds, or less once a stop is requested (dt_s <= 0: returns at once). Any dt_s is safe.
  virtual void sleep_s(double dt_s) = 0;
  // Waits dt_s seconds whatever signal arrives (dt_s <= 0: returns at once).
  virtual void sleep_through_s(double dt_s) = 0;
  [[nodiscard]] virtual bool is_virtual() const = 0;
};

// std::chrono::steady_clock; sleep_s really sleeps, and wakes on a stop request.
class SteadyClock final : public Clock {
 public:
  [[nodiscard]] double now_s() const override;
  void sleep_s(double dt_s) override;
  void sleep_through_s(double dt_s) override;
  [[nodiscard]] bool is_virtual() const override { return false; }
};

// Time moves only when someone sleeps (or advance_s is called). Thread-safe: the value is atomic, and
// concurrent sleepers each advance it by their own interval.
class VirtualClock final : public Clock {
 public:
  explicit VirtualClock(double start_s = 0.0) : now_s_(start_s) {}
  [[nodiscard]] double now_s() const override { return now_s_.load(std::memory_order_acquire); }
  void sleep_s(double dt_s) override { advance_s(dt_s); }
  void sleep_through_s(double dt_s) override { advance_s(dt_s); }
  void advance_s(double dt_s);
  [[nodiscard]] bool is_virtual() const override { return true; }

 private:
  std::atomic<double> now_s_;
};

}  // namespace hh
