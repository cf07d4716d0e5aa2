#include "common/clock.hpp"

#include <chrono>
#include <thread>

namespace hh {

double SteadyClock::now_s() const {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

void SteadyClock::sleep_s(double dt_s) {
  if (dt_s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(dt_s));
}

void VirtualClock::advance_s(double dt_s) {
  if (!(dt_s > 0)) return;
  double t = now_s_.load(std::memory_order_relaxed);
  while (!now_s_.compare_exchange_weak(t, t + dt_s, std::memory_order_acq_rel)) {
  }
}

}  // namespace hh
