// SPDX-License-Identifier: MIT
#include "harness/option_checks.hpp"

#include <cmath>
#include <string>

#include <fmt/format.h>

#include "common/echo.hpp"

namespace hh::cli {
namespace {

CLI::Validator number_check(const char* name, const char* rule, bool (*accept)(double)) {
  return CLI::Validator(
      [rule, accept](std::string& text) -> std::string {
        double v = 0;
        std::size_t used = 0;
        try {
          v = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        // std::stod stops at trailing garbage; "1e999" is out of range.
        if (used == 0 || used != text.size()) return fmt::format("{} is not a number", echo(text));
        if (!std::isfinite(v) || !accept(v)) return fmt::format("{} must be {}", echo(text), rule);
        return {};
      },
      rule, name);
}

}  // namespace

CLI::Validator finite_positive() {
  return number_check("FINITE_POSITIVE", "a finite number > 0", [](double v) { return v > 0; });
}
CLI::Validator finite_non_negative() {
  return number_check("FINITE_NON_NEGATIVE", "a finite number >= 0", [](double v) { return v >= 0; });
}
CLI::Validator finite_number() {
  return number_check("FINITE", "a finite number", [](double) { return true; });
}

}  // namespace hh::cli
