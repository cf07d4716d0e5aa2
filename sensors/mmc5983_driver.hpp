// SPDX-License-Identifier: MIT
#pragma once
// MEMSIC MMC5983MA over I2C: product-ID check, software reset, bandwidth, one-shot and continuous modes,
// 18-bit decode, SET/RESET offset cancellation as a mode (each sample a SET and a RESET conversion:
// field = (M_set − M_reset)/2, offset = (M_set + M_reset)/2, tracked per pair), temperature channel.
// Control registers are write-only, so the driver keeps shadow copies and starts from a software reset.
#include <array>

#include "common/errors.hpp"
#include "sensors/magnetometer.hpp"
#include "sensors/mmc5983_registers.hpp"

namespace hh::sensors {

// The temperature channel did not finish (Meas_T_Done never set): a fault of the channel, not of the bus or
// the magnetic measurement, which go on working.
class TemperatureUnavailable : public HardwareError {
 public:
  using HardwareError::HardwareError;
};

class Mmc5983Driver final : public Magnetometer {
 public:
  // Throws hh::InputError for settings the chip cannot take.
  Mmc5983Driver(I2cBus& bus, Clock& clock, Mmc5983Settings settings = {}, DriverOptions options = {});

  [[nodiscard]] SensorKind kind() const override { return SensorKind::mmc5983; }
  [[nodiscard]] SensorSettings settings() const override { return settings_; }
  [[nodiscard]] std::string description() const override;
  // Product ID, software reset (10 ms), bandwidth, a SET pulse (known polarity), continuous mode if asked.
  void initialise() override;
  void start_measurement() override;
  bool data_ready() override;
  [[nodiscard]] double next_poll_time_s() const override { return next_poll_s_; }
  Sample read_result() override;
  [[nodiscard]] double measurement_time_s() const override;
  [[nodiscard]] double max_rate_hz() const override;
  SelfTestResult self_test() override;

  // One temperature conversion (blocking, a few ms); not in continuous mode. Throws TemperatureUnavailable when
  // Meas_T_Done never sets (a stuck flag some parts show), another HardwareError for a bus failure.
  double read_temperature_C();

  static void validate(const Mmc5983Settings& settings);
  [[nodiscard]] double conversion_time_s() const;  // one field conversion at the bandwidth

 private:
  enum class Phase { idle, set_pulse, measuring_set, reset_pulse, measuring_reset, measuring, done };
  void write_control0(std::uint8_t command_bits);
  void begin_conversion(Phase phase);
  // Polls Meas_M_Done once; true when done. Throws when overdue.
  bool conversion_done();
  std::array<std::uint8_t, 7> read_data_registers();

  Mmc5983Settings settings_;
  std::uint8_t bw_bits_ = 0;
  std::array<std::uint8_t, 4> shadow_{};  // Control 0–3 as last written (persistent bits only)
  Phase phase_ = Phase::idle;
  double sample_start_s_ = 0;
  double conversion_start_s_ = 0;
  double first_mid_s_ = 0;  // middle of the SET conversion of a pair
  double next_poll_s_ = 0;
  double deadline_s_ = 0;
  std::array<std::int32_t, 3> raw_set_{};
  std::array<std::int32_t, 3> raw_reset_{};
  RepeatCounter repeats_;
};

}  // namespace hh::sensors
