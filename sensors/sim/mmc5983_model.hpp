// SPDX-License-Identifier: MIT
#pragma once
// Register-level MEMSIC MMC5983MA: the register map of docs/hardware.md, "MMC5983MA", with write-only control
// registers (they read 0), self-clearing command bits, conversions that take their bandwidth's time (X, Y, Z in
// parallel), Meas_M_Done / Meas_T_Done, continuous mode, a 10 ms software reset during which the chip does
// not answer, SET/RESET polarity, and the physics:
//   code = round(131072 + offset(T) ± 163.84 · (S·R·B + h + noise)), clipped to 0 … 262143,
// with + after SET and − after RESET, and a bridge offset that drifts with temperature.
#include <array>
#include <cstdint>
#include <optional>

#include "sensors/mmc5983_registers.hpp"
#include "sensors/sim/chip_truth.hpp"
#include "sensors/sim/register_chip.hpp"
#include "sensors/sim/sensor_physics.hpp"

namespace hh::sensors::sim {

struct Mmc5983ModelParams {
  MountingParams mounting;
  double noise_nT_at_100Hz = 40.0;  // 0.4 mG RMS; scales as sqrt(BW/100 Hz) (57, 80, 113 nT) — assumed
  Eigen::Vector3d bridge_offset_counts = Eigen::Vector3d::Zero();        // at 25 °C
  Eigen::Vector3d offset_tempco_counts_per_C = Eigen::Vector3d::Zero();  // drift of the offset
  double temperature_C = 25.0;                                           // at Clock time 0
  double temperature_drift_C_per_h = 0.0;
  std::uint64_t seed = 2;
  FaultPlan fault;
  // Residual magnetisation: a field beyond the threshold on an axis leaves that axis reading
  // ±hysteresis_offset_uT (the field's sign) until the next SET or RESET pulse. Threshold 0: off.
  double hysteresis_threshold_uT = 0;
  double hysteresis_offset_uT = 0;
  // Its temperature profile's start and drift are temperature_C and temperature_drift_C_per_h above.
  ChipImperfections imperfections;
  PopulationSpread population;
};
[[nodiscard]] Mmc5983ModelParams default_mmc5983_params();

class Mmc5983Model final : public RegisterChip {
 public:
  Mmc5983Model(const Clock& clock, FieldSource field, Mmc5983ModelParams params);

  [[nodiscard]] ChipTruth truth() const;
  [[nodiscard]] const Mmc5983ModelParams& params() const { return params_; }
  [[nodiscard]] std::uint64_t conversions() const { return conversions_; }
  [[nodiscard]] double temperature_at_C(double t_s) const;
  [[nodiscard]] Eigen::Vector3d bridge_offset_counts_at(double t_s) const;
  [[nodiscard]] double noise_uT_rms() const;
  // +1 after SET, −1 after RESET.
  [[nodiscard]] int polarity() const { return polarity_; }

 protected:
  void update(double now_s) override;
  [[nodiscard]] std::uint8_t read_register(std::uint8_t reg) override;
  void write_register(std::uint8_t reg, std::uint8_t value) override;
  [[nodiscard]] bool responsive(double now_s) const override { return now_s >= reset_until_s_; }

 private:
  void software_reset(double now_s);
  void latch_field(double start_s);
  void latch_temperature(double t_s);
  [[nodiscard]] double field_time_s() const {
    return mmc5983::measurement_time_s(control1_ & mmc5983::ctrl1_bw_mask);
  }

  Mmc5983ModelParams params_;
  SensorPhysics physics_;
  std::array<std::uint8_t, 7> data_{};
  std::uint8_t tout_ = 0;
  std::uint8_t status_ = 0;
  std::uint8_t control0_ = 0;  // persistent bits only (INT_meas_done_en, Auto_SR_en)
  std::uint8_t control1_ = 0;  // BW, inhibits
  std::uint8_t control2_ = 0;
  std::uint8_t control3_ = 0;
  int polarity_ = +1;  // the chip does a SET at power-on
  double reset_until_s_ = 0;
  std::optional<double> field_start_s_;
  std::optional<double> temperature_start_s_;
  bool cmm_active_ = false;
  double cmm_start_s_ = 0;
  double cmm_period_s_ = 0;
  std::int64_t cmm_done_ = 0;
  std::uint64_t conversions_ = 0;
  Eigen::Vector3d residual_uT_ = Eigen::Vector3d::Zero();
};

}  // namespace hh::sensors::sim
