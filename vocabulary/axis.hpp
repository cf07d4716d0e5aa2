// SPDX-License-Identifier: MIT
#pragma once
// The cage's three coil axes (cage frame), "x", "y", "z": a supply's axis in the cage file, run.sqlite's
// read-backs and the reports.
#include <optional>
#include <string_view>

namespace hh {

enum class Axis { x, y, z };
inline constexpr Axis kAxes[] = {Axis::x, Axis::y, Axis::z};
[[nodiscard]] const char* to_string(Axis axis);
[[nodiscard]] std::optional<Axis> parse_axis(std::string_view text);
// 0, 1, 2: the component of a vector in the cage frame.
[[nodiscard]] constexpr int index_of(Axis axis) { return static_cast<int>(axis); }

}  // namespace hh
