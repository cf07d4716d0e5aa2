// SPDX-License-Identifier: MIT
#pragma once
// Numbers in refusal and warning messages: short, and never silently "nan".
#include <string>

#include <Eigen/Core>

namespace hh::calib {

[[nodiscard]] std::string fmt_g(double value, int digits = 6);
[[nodiscard]] std::string fmt_vec(const Eigen::Vector3d& v, int digits = 6);

}  // namespace hh::calib
