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

CLI::Validator integer_in(long lo, long hi, const char* note) {
  return CLI::Validator(
      [lo, hi, note](std::string& text) -> std::string {
        long v = 0;
        std::size_t used = 0;
        try {
          v = std::stol(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != text.size()) return fmt::format("{} is not an integer", echo(text));
        if (v < lo || v > hi) return fmt::format("{} must be in [{}, {}]{}", echo(text), lo, hi, note);
        return {};
      },
      fmt::format("INT in [{}, {}]", lo, hi), "INTEGER_IN");
}

void refuse_empty_values(CLI::App& app) {
  const CLI::Validator non_empty(
      [](std::string& text) -> std::string {
        if (text.find_first_not_of(" \t") == std::string::npos)
          return "an empty value (give one, or leave the option out for its default)";
        return {};
      },
      "", "NON_EMPTY");
  for (CLI::Option* option : app.get_options())
    if (option->get_type_size_max() > 0) option->check(non_empty);
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) refuse_empty_values(*sub);
}

}  // namespace hh::cli
