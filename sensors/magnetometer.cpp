// SPDX-License-Identifier: MIT
#include "sensors/magnetometer.hpp"

#include <algorithm>

#include <fmt/format.h>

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

void Magnetometer::throw_not_ready(double elapsed_s, const char* flag) const {
  throw HardwareError(
      fmt::format("{}: data not ready {:.1f} ms after the measurement started (a measurement takes {:.1f} ms at {}): "
                  "{} never set",
                  description(), elapsed_s * 1e3, measurement_time_s() * 1e3, describe(settings()), flag));
}

}  // namespace hh::sensors
