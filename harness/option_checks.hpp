// SPDX-License-Identifier: MIT
#pragma once
// Checks for command-line options. CLI11's PositiveNumber lets "nan" through (NaN <= 0 is false) and prints a
// refused bound such as DBL_MAX in full; these refuse NaN and infinity and echo the value bounded. And CLI11 turns
// an empty value into 0 for a number and keeps it for a string: `--lat ''` was the equator, `--live ''` no live
// view; refuse_empty_values refuses that for every option of every subcommand.
#include <CLI/CLI.hpp>

namespace hh::cli {

// A finite number > 0.
[[nodiscard]] CLI::Validator finite_positive();
// A finite number >= 0.
[[nodiscard]] CLI::Validator finite_non_negative();
// A finite number.
[[nodiscard]] CLI::Validator finite_number();
// An integer in [lo, hi] ("0" is refused when lo > 0: it is not "the default").
[[nodiscard]] CLI::Validator integer_in(long lo, long hi, const char* note = "");

// Adds, to every option of `app` and of its subcommands (positionals included) that takes a value, a check that
// refuses an empty or blank value with exit 2, naming the option. Call once, after every option is added.
void refuse_empty_values(CLI::App& app);

}  // namespace hh::cli
