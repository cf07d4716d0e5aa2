// SPDX-License-Identifier: MIT
#pragma once
// One magnetometer on an I2C bus. The split-phase calls (start, data_ready, read_result) never block, so a
// campaign runner can interleave both chips on one bridge in virtual or real time; read() is the simple
// blocking form built on them. Conversion times are honoured through the Clock: no data before it is ready.
#include <string>
#include <vector>

#include "common/clock.hpp"
#include "sensors/i2c_bus.hpp"
#include "sensors/sample.hpp"

namespace hh::sensors {

struct SelfTestResult {
  bool passed = false;
  std::vector<std::string> lines;  // one per check: what was measured, what was expected, ok/FAILED
};

struct DriverOptions {
  // `frozen` is flagged once this many consecutive conversions are bit-identical. Real noise makes even
  // 3 repeats rare (RM3100 at cycle count 50: ~1e-2 per pair of samples); 8 is about 1e-7.
  std::uint32_t frozen_after_identical = 8;
  // Data not ready this long after its nominal time (plus 4 × the conversion) is a "data never ready" error.
  double data_ready_margin_s = 0.02;
};

class Magnetometer {
 public:
  virtual ~Magnetometer() = default;
  Magnetometer(const Magnetometer&) = delete;
  Magnetometer& operator=(const Magnetometer&) = delete;

  [[nodiscard]] virtual SensorKind kind() const = 0;
  [[nodiscard]] virtual SensorSettings settings() const = 0;
  // e.g. "RM3100 at 0x20 on MCP2221A SN 0001 (/dev/hidraw3)".
  [[nodiscard]] virtual std::string description() const = 0;

  // Checks the chip identity and applies the settings. Throws hh::HardwareError (wrong chip, NACK, ...).
  virtual void initialise() = 0;

  // Starts one sample (in continuous mode: waits for the chip's next one).
  virtual void start_measurement() = 0;
  // True once the sample can be read. Never blocks: does at most a few bus transfers, and none before the
  // nominal conversion time. Throws hh::HardwareError once the data is overdue ("data never ready").
  virtual bool data_ready() = 0;
  // Clock time at which data_ready() can next make progress: sleep until then rather than spin.
  [[nodiscard]] virtual double next_poll_time_s() const = 0;
  // Reads and decodes the sample. Read before data_ready() was true, it is flagged stale.
  virtual Sample read_result() = 0;

  // start_measurement, wait for data_ready, read_result. Honours the stop signal while waiting.
  Sample read();

  // Nominal time from start_measurement to data ready at the settings in force.
  [[nodiscard]] virtual double measurement_time_s() const = 0;
  // The chip's own maximum sample rate at these settings (bus time not counted).
  [[nodiscard]] virtual double max_rate_hz() const = 0;

  // Identity check plus the chip's own self-test where it has one. Leaves the settings in force.
  virtual SelfTestResult self_test() = 0;

 protected:
  Magnetometer(I2cBus& bus, Clock& clock, DriverOptions options) : bus_(bus), clock_(clock), options_(options) {}
  // "data never ready": `elapsed_s` since the measurement started, `flag` the chip's data-ready bit.
  [[noreturn]] void throw_not_ready(double elapsed_s, const char* flag) const;
  I2cBus& bus_;
  Clock& clock_;
  DriverOptions options_;
};

}  // namespace hh::sensors
