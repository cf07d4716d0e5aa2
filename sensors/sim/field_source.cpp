// SPDX-License-Identifier: MIT
#include "sensors/sim/field_source.hpp"

#include <cmath>
#include <numbers>

namespace hh::sensors::sim {

FieldSource fixed_field(const Eigen::Vector3d& field_uT) {
  return [field_uT](double) { return field_uT; };
}

FieldSource rotating_field(double magnitude_uT, double period_s, double turns) {
  return [=](double t_s) {
    const double phase = t_s / period_s;
    const double u = phase - std::floor(phase);                    // 0..1 within the period
    const double z = 1.0 - 2.0 * (1.0 - std::abs(2.0 * u - 1.0));  // +1 → −1 → +1
    const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double azimuth = 2.0 * std::numbers::pi * turns * phase;
    return Eigen::Vector3d(magnitude_uT * rho * std::cos(azimuth), magnitude_uT * rho * std::sin(azimuth),
                           magnitude_uT * z);
  };
}

}  // namespace hh::sensors::sim
