// SPDX-License-Identifier: MIT
#include "cage/characterization_check.hpp"

#include <cmath>

#include <fmt/format.h>

#include "calib/errors.hpp"

namespace hh::cage {

void refuse_absurd_characterization(const Eigen::Matrix3d& fitted, const Eigen::Vector3d& ambient,
                                    const Eigen::Matrix3d& configured, double residual_rms_uT, double field_rms_uT,
                                    const std::string& what, const CharacterizationLimits& limits) {
  auto refuse = [&](const std::string& why) {
    throw calib::CalibrationRefused(fmt::format(
        "{} is refused, nothing written: {} (a reference read wrongly? check its column, unit and quality)", what,
        why));
  };
  if (!fitted.allFinite() || !ambient.allFinite() || !std::isfinite(residual_rms_uT))
    refuse("the fit has non-finite numbers");
  if (residual_rms_uT > limits.max_residual_relative * field_rms_uT)
    refuse(fmt::format(
        "its residual RMS {:.4g} µT is {:.2g} % of the RMS |B| {:.4g} µT of its points (at most "
        "{:g} %)",
        residual_rms_uT, 100 * residual_rms_uT / field_rms_uT, field_rms_uT, 100 * limits.max_residual_relative));
  const char* axes[] = {"x", "y", "z"};
  for (int j = 0; j < 3; ++j) {
    const double got = fitted.col(j).norm(), configured_j = configured.col(j).norm();
    if (!(got <= limits.max_coil_constant_factor * configured_j &&
          got * limits.max_coil_constant_factor >= configured_j))
      refuse(fmt::format("coil constant {} is {:.5g} µT/A against {:.5g} µT/A configured (more than a factor {:g})",
                         axes[j], got, configured_j, limits.max_coil_constant_factor));
  }
}

}  // namespace hh::cage
