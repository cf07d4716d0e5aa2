#include "sensors/magnetometer.hpp"

#include <algorithm>

#include "common/stop_signal.hpp"

namespace hh::sensors {

Sample Magnetometer::read() {
  start_measurement();
  while (!data_ready()) {
    stop_signal::throw_if_requested();
    clock_.sleep_s(std::max(0.0, next_poll_time_s() - clock_.now_s()));
  }
  return read_result();
}

}  // namespace hh::sensors
