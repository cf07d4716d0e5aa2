#include "sensors/sim/sensor_physics.hpp"

#include <numbers>

#include <Eigen/Geometry>

namespace hh::sensors::sim {

Eigen::Matrix3d sensor_from_cage_rpy_deg(const std::array<double, 3>& rpy) {
  const double k = std::numbers::pi / 180.0;
  const Eigen::Matrix3d cage_from_sensor = (Eigen::AngleAxisd(rpy[2] * k, Eigen::Vector3d::UnitZ()) *
                                            Eigen::AngleAxisd(rpy[1] * k, Eigen::Vector3d::UnitY()) *
                                            Eigen::AngleAxisd(rpy[0] * k, Eigen::Vector3d::UnitX()))
                                               .toRotationMatrix();
  return cage_from_sensor.transpose();
}

SensorPhysics::SensorPhysics(MountingParams mounting, FieldSource field, std::uint64_t seed)
    : mounting_(std::move(mounting)), field_(std::move(field)), rng_(seed) {}

Eigen::Vector3d SensorPhysics::sensed_field_uT(double t_s) const {
  return mounting_.soft_iron * (mounting_.sensor_from_cage * field_(t_s)) + mounting_.hard_iron_uT;
}

double SensorPhysics::noise(double sigma) { return sigma > 0 ? sigma * normal_(rng_) : 0.0; }

}  // namespace hh::sensors::sim
