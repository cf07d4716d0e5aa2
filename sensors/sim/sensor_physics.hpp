#pragma once
// The field a chip senses: B_sensor = S · R · B_cage(t) + h, with R the mounting rotation (cage → sensor
// frame), S the soft-iron matrix (scale errors and cross-coupling of the board and the chip), h the hard
// iron (µT). Noise is added by the chip models, which know their figures; the RNG is seeded.
#include <array>
#include <cstdint>
#include <random>

#include <Eigen/Core>

#include "sensors/sim/faults.hpp"
#include "sensors/sim/field_source.hpp"
#include "sensors/sim/sensor_truth.hpp"

namespace hh::sensors::sim {

struct MountingParams {
  Eigen::Matrix3d sensor_from_cage = Eigen::Matrix3d::Identity();  // R
  Eigen::Matrix3d soft_iron = Eigen::Matrix3d::Identity();         // S
  Eigen::Vector3d hard_iron_uT = Eigen::Vector3d::Zero();          // h
};

// R_cage_from_sensor = Rz(yaw)·Ry(pitch)·Rx(roll); returns its transpose, sensor_from_cage.
[[nodiscard]] Eigen::Matrix3d sensor_from_cage_rpy_deg(const std::array<double, 3>& roll_pitch_yaw_deg);

class SensorPhysics {
 public:
  SensorPhysics(MountingParams mounting, FieldSource field, std::uint64_t seed);
  // Noise-free field at the sensor at Clock time t.
  [[nodiscard]] Eigen::Vector3d sensed_field_uT(double t_s) const;
  // One normal deviate with standard deviation sigma.
  [[nodiscard]] double noise(double sigma);
  [[nodiscard]] const MountingParams& mounting() const { return mounting_; }
  // The reading model in the cage frame: reading = K·B_cage + b with K = S·R, b = h.
  [[nodiscard]] Eigen::Matrix3d K() const { return mounting_.soft_iron * mounting_.sensor_from_cage; }
  // The truth record's mounting part (R, S, h, K, b) and the chip's identity and fault.
  [[nodiscard]] SensorTruth truth(SensorKind sensor, std::uint8_t address, std::uint64_t seed,
                                  const FaultPlan& fault) const;

 private:
  MountingParams mounting_;
  FieldSource field_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace hh::sensors::sim
