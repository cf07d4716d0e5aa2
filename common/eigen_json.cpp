// SPDX-License-Identifier: MIT
#include "common/eigen_json.hpp"

#include <fmt/format.h>

#include "common/errors.hpp"

namespace hh {
namespace {

bool is_numbers(const nlohmann::json& j, std::size_t n) {
  if (!j.is_array() || j.size() != n) return false;
  for (const auto& e : j)
    if (!e.is_number()) return false;
  return true;
}

}  // namespace

nlohmann::json json_of(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

nlohmann::json json_of(const Eigen::Matrix3d& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back(json_of(Eigen::Vector3d(m.row(r).transpose())));
  return rows;
}

Eigen::Vector3d vector3_of(const nlohmann::json& j, std::string_view what) {
  if (!is_numbers(j, 3)) throw InputError(fmt::format("{}: expected [x, y, z]", what));
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

Eigen::Matrix3d matrix3_of(const nlohmann::json& j, std::string_view what) {
  if (!j.is_array() || j.size() != 3) throw InputError(fmt::format("{}: expected 3 rows of 3 numbers", what));
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r) {
    if (!is_numbers(j[static_cast<std::size_t>(r)], 3))
      throw InputError(fmt::format("{}: expected 3 rows of 3 numbers", what));
    for (int c = 0; c < 3; ++c) m(r, c) = j[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)].get<double>();
  }
  return m;
}

}  // namespace hh
