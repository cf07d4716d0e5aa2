// SPDX-License-Identifier: MIT
#pragma once
// Register-level PNI RM3100: the register map of docs/hardware.md, "RM3100", with POLL and CMM conversions that take
// their real time (3 axes one after the other, CC/88 kHz each), DRDY in STATUS cleared as HSHAKE says, the
// handshake NACK flags, cycle-count registers that set gain and noise, TMRC rate, BIST, and the physics:
// counts = round(gain(CC) · (S·R·B + h + noise)), clipped at the saturation field.
#include <array>
#include <cstdint>
#include <optional>

#include "sensors/rm3100_registers.hpp"
#include "sensors/sim/chip_truth.hpp"
#include "sensors/sim/register_chip.hpp"
#include "sensors/sim/sensor_physics.hpp"

namespace hh::sensors::sim {

struct Rm3100ModelParams {
  std::uint8_t address = 0x20;
  MountingParams mounting;
  double noise_nT_at_cc200 = 15.0;  // RMS per axis; scales as sqrt(200/CC) (≈30 nT at 50, 21 at 100)
  double saturation_uT = rm3100::full_scale_uT;
  std::uint64_t seed = 1;
  FaultPlan fault;
  ChipImperfections imperfections;  // none by default
  PopulationSpread population;      // drawn per run seed by apply_seed when any spread is given
};
// Defaults that resemble a chip on a real board (a degree of mounting error, ~1 % scale errors, a few µT of
// hard iron); the CLI and the campaign runner use these unless the simulation config says otherwise.
[[nodiscard]] Rm3100ModelParams default_rm3100_params();

class Rm3100Model final : public RegisterChip {
 public:
  Rm3100Model(const Clock& clock, FieldSource field, Rm3100ModelParams params);

  [[nodiscard]] ChipTruth truth() const;
  [[nodiscard]] const Rm3100ModelParams& params() const { return params_; }
  [[nodiscard]] std::uint64_t conversions() const { return conversions_; }
  // Per-axis noise (µT RMS) at the cycle counts in the registers.
  [[nodiscard]] Eigen::Vector3d noise_uT_rms() const;

 protected:
  void update(double now_s) override;
  [[nodiscard]] std::uint8_t read_register(std::uint8_t reg) override;
  void write_register(std::uint8_t reg, std::uint8_t value) override;
  void after_read(std::uint8_t first, std::size_t count) override;

 private:
  [[nodiscard]] std::uint16_t cycle_count(int axis) const;
  [[nodiscard]] double axis_time_s(int axis) const;
  [[nodiscard]] double conversion_time_s(std::uint8_t axes) const;
  void latch(double start_s, std::uint8_t axes);  // one conversion that started at start_s
  void finish_bist();
  void set_drdy();
  void stop_cmm();

  Rm3100ModelParams params_;
  SensorPhysics physics_;
  std::array<std::uint8_t, rm3100::last_register + 1> regs_{};  // plain read/write registers
  std::array<std::int32_t, 3> results_{};
  bool drdy_ = false;
  // A single measurement (or BIST) in progress.
  std::optional<double> single_start_s_;
  std::uint8_t single_axes_ = 0;
  bool single_is_bist_ = false;
  // Continuous mode.
  bool cmm_active_ = false;
  double cmm_start_s_ = 0;
  double cmm_period_s_ = 0;
  std::int64_t cmm_done_ = 0;
  std::uint8_t cmm_axes_ = 0;
  std::uint64_t conversions_ = 0;
};

}  // namespace hh::sensors::sim
