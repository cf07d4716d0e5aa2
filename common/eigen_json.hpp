// SPDX-License-Identifier: MIT
#pragma once
// Eigen values in JSON as the run store and results.json write them: a 3-vector as [x, y, z], a 3x3 matrix as
// an array of its 3 rows. Readers refuse any other shape, naming what they were reading.
#include <string_view>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace hh {

[[nodiscard]] nlohmann::json json_of(const Eigen::Vector3d& v);
[[nodiscard]] nlohmann::json json_of(const Eigen::Matrix3d& m);
// hh::InputError "WHAT: expected [x, y, z]" / "WHAT: expected 3 rows of 3 numbers".
[[nodiscard]] Eigen::Vector3d vector3_of(const nlohmann::json& j, std::string_view what);
[[nodiscard]] Eigen::Matrix3d matrix3_of(const nlohmann::json& j, std::string_view what);

}  // namespace hh
