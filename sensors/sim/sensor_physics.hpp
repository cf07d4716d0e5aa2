// SPDX-License-Identifier: MIT
#pragma once
// The field a chip senses: B_sensor = S · R · B_cage(t) + h, with R the mounting rotation (cage → sensor
// frame), S the soft-iron matrix (scale errors and cross-coupling of the board and the chip), h the hard
// iron (µT). On top of that, each off unless configured (ChipImperfections): the element's nonlinearity
// x + k2·x² + k3·x³ per axis, the board temperature's effect on sensitivity and offset, 1/f noise below a
// corner frequency and jitter of the true sampling instant. White noise is added by the chip models, which
// know their figures; every random process has its own seeded generator, so switching one effect on leaves
// the others' draws as they were.
#include <array>
#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "sensors/sim/chip_truth.hpp"
#include "sensors/sim/faults.hpp"
#include "sensors/sim/field_source.hpp"

namespace hh::sensors::sim {

struct MountingParams {
  Eigen::Matrix3d sensor_from_cage = Eigen::Matrix3d::Identity();  // R
  Eigen::Matrix3d soft_iron = Eigen::Matrix3d::Identity();         // S
  Eigen::Vector3d hard_iron_uT = Eigen::Vector3d::Zero();          // h
};

// The board's temperature over Clock time: start + warm-up·(1 − e^(−t/τ)) + drift·t + swing·sin(2πt/period).
struct TemperatureProfile {
  double start_C = 25.0;
  double drift_C_per_h = 0.0;
  double warmup_C = 0.0;
  double warmup_tau_s = 900.0;
  double swing_C = 0.0;  // the lab's air conditioning cycle
  double swing_period_s = 3600.0;
  [[nodiscard]] double at_C(double t_s) const;
};

struct ChipImperfections {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();        // in the cage (m, cage frame, from the centre)
  Eigen::Vector3d quadratic_per_uT = Eigen::Vector3d::Zero();  // k2 per axis
  Eigen::Vector3d cubic_per_uT2 = Eigen::Vector3d::Zero();     // k3 per axis
  // Relative change of the sensitivity, and offset change, per °C from 25 °C (not removed by SET/RESET).
  Eigen::Vector3d sensitivity_tempco_per_C = Eigen::Vector3d::Zero();
  Eigen::Vector3d offset_tempco_uT_per_C = Eigen::Vector3d::Zero();
  TemperatureProfile temperature;
  double flicker_corner_hz = 0;  // 0: white noise only
  double sample_jitter_s = 0;    // σ of the true sampling instant about the nominal one
  // A change of the chip itself after its draw ([<chip>.shift]: a simulated vibration test): S's rows scaled by
  // 1 + scale_ppm·10⁻⁶ (each sensing axis's gain) and h moved by offset_uT. The truth records the changed chip.
  Eigen::Vector3d shift_scale_ppm = Eigen::Vector3d::Zero();
  Eigen::Vector3d shift_offset_uT = Eigen::Vector3d::Zero();
};

// The spread of a chip population (one chip drawn per seed: draw_chip). All σ, all off by default.
struct PopulationSpread {
  double sensitivity_sigma_relative = 0;  // each axis's gain
  double cross_axis_sigma = 0;            // each off-diagonal of S (fraction of the axis's sensitivity)
  double nonorthogonality_sigma_deg = 0;  // the sensing axes' angles away from 90°
  double mounting_sigma_deg = 0;          // roll, pitch and yaw of the chip on the board and the board in the cage
  Eigen::Vector3d hard_iron_mean_uT = Eigen::Vector3d::Zero();
  Eigen::Vector3d hard_iron_sigma_uT = Eigen::Vector3d::Zero();
  double linearity_fraction = 0;  // the datasheet's nonlinearity, as a fraction of linearity_range_uT
  double linearity_range_uT = 200;
  double sensitivity_tempco_sigma_per_C = 0;
  double offset_tempco_sigma_uT_per_C = 0;
  // The draw's own seed ([<chip>.population] seed): the same chip in runs of different --seed (its noise still
  // follows --seed), as one flight unit calibrated before and after a test. Absent: drawn from --seed.
  std::optional<std::uint64_t> seed;
  [[nodiscard]] bool any() const;
};

// One chip of the population: mounting and imperfections drawn from `rng`; keys not drawn keep their values.
void draw_chip(const PopulationSpread& spread, std::mt19937_64& rng, MountingParams& mounting,
               ChipImperfections& imperfections);

// R_cage_from_sensor = Rz(yaw)·Ry(pitch)·Rx(roll); returns its transpose, sensor_from_cage.
[[nodiscard]] Eigen::Matrix3d sensor_from_cage_rpy_deg(const std::array<double, 3>& roll_pitch_yaw_deg);

// Noise whose spectrum falls as 1/f below a corner: a bank of Ornstein–Uhlenbeck processes one decade apart
// (corners f_c, f_c/10, … six decades down), each of variance S_w·f_c·ln 10 — a 1/f spectrum S_w·f_c/f carries
// that variance per decade, S_w being the white noise's one-sided density. Evaluated at increasing times.
class FlickerNoise {
 public:
  FlickerNoise(double corner_hz, double white_density_uT2_per_Hz, std::uint64_t seed, int decades = 6);
  [[nodiscard]] double at(double t_s);
  [[nodiscard]] double stationary_variance() const;

 private:
  std::vector<double> tau_s_, sigma_, state_;
  double last_t_ = 0;
  bool started_ = false;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

class SensorPhysics {
 public:
  SensorPhysics(MountingParams mounting, FieldSource field, std::uint64_t seed, ChipImperfections imperfections = {});
  // Noise-free field at the sensor at Clock time t: mounting, nonlinearity and temperature.
  [[nodiscard]] Eigen::Vector3d sensed_field_uT(double t_s) const;
  // The field of one conversion meant for time t: sampled at t plus the jitter.
  [[nodiscard]] Eigen::Vector3d sample_field_uT(double t_s);
  // One normal deviate with standard deviation sigma.
  [[nodiscard]] double noise(double sigma);
  // The 1/f part of the noise of an axis at t, for white noise sigma over a noise bandwidth (0 when off).
  [[nodiscard]] double flicker(int axis, double t_s, double sigma_uT, double bandwidth_hz);
  [[nodiscard]] double temperature_C(double t_s) const { return imperfections_.temperature.at_C(t_s); }
  [[nodiscard]] const MountingParams& mounting() const { return mounting_; }
  [[nodiscard]] const ChipImperfections& imperfections() const { return imperfections_; }
  // The reading model in the cage frame: reading = K·B_cage + b with K = S·R, b = h (at 25 °C, linear part).
  [[nodiscard]] Eigen::Matrix3d K() const { return mounting_.soft_iron * mounting_.sensor_from_cage; }
  // The truth record's mounting part (R, S, h, K, b), the imperfections, the chip's identity and fault.
  [[nodiscard]] ChipTruth truth(SensorKind sensor, std::uint8_t address, std::uint64_t seed, const FaultPlan& fault,
                                double now_s) const;

 private:
  MountingParams mounting_;
  FieldSource field_;
  ChipImperfections imperfections_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::mt19937_64 jitter_rng_;
  std::uint64_t seed_;
  std::vector<FlickerNoise> flicker_;  // per axis, made on first use
};

}  // namespace hh::sensors::sim
