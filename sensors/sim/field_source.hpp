// SPDX-License-Identifier: MIT
#pragma once
// The true field in the cage frame (µT) as a function of Clock time. In a campaign the rig wires it to the
// simulated cage; standalone (`harness sensors read --sim`) it is a fixed field or a slow tumble.
#include <functional>

#include <Eigen/Core>

namespace hh::sensors::sim {

using FieldSource = std::function<Eigen::Vector3d(double t_s)>;

[[nodiscard]] FieldSource fixed_field(const Eigen::Vector3d& field_uT);

// A field of constant magnitude whose direction sweeps the whole sphere: over each period the polar
// coordinate z/|B| runs linearly from +1 to −1 and back (equal area per unit time) while the azimuth makes
// `turns` turns — as if the sensor were tumbled slowly by hand, so a calibration sees every direction.
[[nodiscard]] FieldSource rotating_field(double magnitude_uT, double period_s, double turns);

}  // namespace hh::sensors::sim
