// SPDX-License-Identifier: MIT
#pragma once
// PNI RM3100 over I2C: REVID check, cycle counts (read back), single POLL measurements or continuous mode
// (CMM at the TMRC rate), DRDY from STATUS, 24-bit decode, gain by cycle count, built-in self-test.
#include "sensors/magnetometer.hpp"
#include "sensors/rm3100_registers.hpp"

namespace hh::sensors {

class Rm3100Driver final : public Magnetometer {
 public:
  // Throws hh::InputError for settings the chip cannot take (address, cycle count, TMRC).
  Rm3100Driver(I2cBus& bus, Clock& clock, Rm3100Settings settings = {}, DriverOptions options = {});

  [[nodiscard]] SensorKind kind() const override { return SensorKind::rm3100; }
  [[nodiscard]] SensorSettings settings() const override { return settings_; }
  [[nodiscard]] std::string description() const override;
  void initialise() override;
  void start_measurement() override;
  bool data_ready() override;
  [[nodiscard]] double next_poll_time_s() const override { return next_poll_s_; }
  Sample read_result() override;
  [[nodiscard]] double measurement_time_s() const override;
  [[nodiscard]] double max_rate_hz() const override;
  SelfTestResult self_test() override;

  // Checks an Rm3100Settings without a bus (for command-line validation). Throws hh::InputError.
  static void validate(const Rm3100Settings& settings);
  // Time for the three axes of one single measurement (they are converted one after the other).
  [[nodiscard]] double conversion_time_s() const;

 private:
  Rm3100Settings settings_;
  bool measuring_ = false;
  bool ready_ = false;
  double start_s_ = 0;
  double ready_s_ = 0;
  double next_poll_s_ = 0;
  double deadline_s_ = 0;
  RepeatCounter repeats_;
};

}  // namespace hh::sensors
