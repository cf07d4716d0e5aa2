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

SensorTruth SensorPhysics::truth(SensorKind sensor, std::uint8_t address, std::uint64_t seed,
                                 const FaultPlan& fault) const {
  SensorTruth t;
  t.sensor = sensor;
  t.address = address;
  t.seed = seed;
  t.sensor_from_cage = mounting_.sensor_from_cage;
  t.soft_iron = mounting_.soft_iron;
  t.hard_iron_uT = mounting_.hard_iron_uT;
  t.K = K();
  t.b_uT = mounting_.hard_iron_uT;
  t.fault = std::string(fault_name(fault.fault));
  t.fault_from_s = fault.from_s;
  return t;
}

double SensorPhysics::noise(double sigma) { return sigma > 0 ? sigma * normal_(rng_) : 0.0; }

}  // namespace hh::sensors::sim
