// SPDX-License-Identifier: MIT
#include "common/eigen_toml.hpp"

#include <fmt/format.h>

namespace hh {

Eigen::Vector3d vector3_at(const TomlSection& section, std::string_view key) {
  const auto v = section.vec3(key);
  return {v[0], v[1], v[2]};
}

Eigen::Matrix3d matrix3_at(const TomlSection& section, std::string_view key) {
  const auto rows = section.vec3_list(key);
  if (rows.size() != 3)
    section.fail(key, fmt::format("must be 3 rows [[xx, xy, xz], [yx, yy, yz], [zx, zy, zz]], got {}", rows.size()));
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = rows[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
  return m;
}

}  // namespace hh
