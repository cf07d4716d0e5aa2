// SPDX-License-Identifier: MIT
#include "calib/numeric_format.hpp"

#include <cstdio>

namespace hh::calib {

std::string fmt_g(double value, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, value);
  return buffer;
}

std::string fmt_vec(const Eigen::Vector3d& v, int digits) {
  char buffer[128];
  std::snprintf(buffer, sizeof buffer, "(%.*g, %.*g, %.*g)", digits, v.x(), digits, v.y(), digits, v.z());
  return buffer;
}

}  // namespace hh::calib
