// SPDX-License-Identifier: MIT
#pragma once
#include <string_view>

namespace hh {
// "0.1.0 (git abc1234)" when built from a git checkout, else "0.1.0".
[[nodiscard]] std::string_view version_string();
// The project version alone, e.g. "0.1.0".
[[nodiscard]] std::string_view version_number();
// Git revision the binary was configured from ("" when unknown).
[[nodiscard]] std::string_view git_revision();
}  // namespace hh
