// SPDX-License-Identifier: MIT
#pragma once
// Eigen values from strict TOML: a 3-vector is an array of 3 numbers, a 3x3 matrix an array of 3 rows.
#include <string_view>

#include <Eigen/Core>

#include "common/toml_config.hpp"

namespace hh {

[[nodiscard]] Eigen::Vector3d vector3_at(const TomlSection& section, std::string_view key);
// Refused (FILE:LINE, key) unless exactly 3 rows of 3 numbers: [[xx, xy, xz], [yx, yy, yz], [zx, zy, zz]].
[[nodiscard]] Eigen::Matrix3d matrix3_at(const TomlSection& section, std::string_view key);

}  // namespace hh
