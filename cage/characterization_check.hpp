// SPDX-License-Identifier: MIT
#pragma once
// A characterisation's result judged before it is written. A fitted coil model that does not describe its own
// readings, or coil constants far from any cage the configuration could be describing, come from a reference
// read wrongly (a quality field taken for the field, a unit read as another, a reading whose count window began
// while the coils ramped), not from the cage: written, such a file loads and drives the cage (one run wrote
// 37 000 µT/A, χ² 2.9e18, exit 0). χ²/dof alone is not the test: a lab's ambient drift between points easily
// gives χ²/dof in the hundreds against an instrument's stated 0.1 nT, and the covariances already widen by it.
#include <string>

#include <Eigen/Core>

namespace hh::cage {

struct CharacterizationLimits {
  double max_residual_relative = 0.01;  // RMS residual of |B| (or of B) over the RMS |B| of the points
  double max_coil_constant_factor = 2;  // fitted against configured coil constant, either way
};

// hh::calib::CalibrationRefused (exit 3), naming what is absurd and saying that nothing was written, when a
// number is not finite, the residual RMS exceeds the limit or a coil constant (a column's norm) is beyond the
// factor from the configured one. `what`: "the scalar characterisation against NAME".
void refuse_absurd_characterization(const Eigen::Matrix3d& fitted_uT_per_A, const Eigen::Vector3d& fitted_ambient_uT,
                                    const Eigen::Matrix3d& configured_uT_per_A, double residual_rms_uT,
                                    double field_rms_uT, const std::string& what,
                                    const CharacterizationLimits& limits = {});

}  // namespace hh::cage
