// SPDX-License-Identifier: MIT
#pragma once
// Number checks for command-line options. CLI11's PositiveNumber lets "nan" through (NaN <= 0 is false) and
// prints a refused bound such as DBL_MAX in full; these refuse NaN and infinity and echo the value bounded.
#include <CLI/CLI.hpp>

namespace hh::cli {

// A finite number > 0.
[[nodiscard]] CLI::Validator finite_positive();
// A finite number >= 0.
[[nodiscard]] CLI::Validator finite_non_negative();
// A finite number.
[[nodiscard]] CLI::Validator finite_number();

}  // namespace hh::cli
