// SPDX-License-Identifier: MIT
#pragma once
// Where a scalar magnetometer's reading sits in one of its lines, and reading it there in time linear in the
// line's length whatever the spec says (the lines come from a device, the pattern from a spec: a backtracking
// regular expression such as ^((a+|[0-9.]+)+)$ against a line of a's never returned, with the coils on).
//
// The grammar: a line is fields split at blanks, tabs, commas and semicolons; the reading is the field
// `column` (from 1), a decimal number (optional sign, digits, a point, an exponent; no inf or nan), in `unit`.
// An optional `quality_column` holds the instrument's quality or lock figure (GEM's Overhauser: 99 best, 00
// no lock), a number compared with `min_quality`. Instead of a column, `pattern` is an RE2 expression
// (https://github.com/google/re2/wiki/Syntax: no backreferences or lookaround, matched in linear time) whose
// first group is the number.
#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace re2 {
class RE2;
}

namespace hh::sensors {

struct ScalarLineFormat {
  int column = 1;
  std::optional<std::string> pattern;
  double uT_per_unit = 1e-3;  // unit nT (the instruments' usual), or 1 for µT
  std::optional<int> quality_column;
  double min_quality = 1;  // with quality_column: a reading below it is not used (no lock)
};

struct ScalarLine {
  std::optional<double> value_uT;  // none: no number where the format puts the reading (a header, a status)
  std::optional<double> quality;   // with quality_column: the figure, when the line has one
};

// A decimal number and nothing else ("+48123.45", "022195.13", "4.8e4"); std::nullopt for anything else,
// inf and nan included.
[[nodiscard]] std::optional<double> parse_decimal(std::string_view text);

class ScalarLineParser {
 public:
  // hh::InputError for a pattern RE2 refuses or without a group, naming it.
  explicit ScalarLineParser(ScalarLineFormat format);
  ~ScalarLineParser();
  ScalarLineParser(ScalarLineParser&&) noexcept;
  ScalarLineParser& operator=(ScalarLineParser&&) noexcept;
  [[nodiscard]] ScalarLine parse(std::string_view line) const;
  [[nodiscard]] const ScalarLineFormat& format() const { return format_; }
  // "column 2" or "pattern P", for messages.
  [[nodiscard]] std::string describe() const;

 private:
  ScalarLineFormat format_;
  std::unique_ptr<re2::RE2> pattern_;
};

}  // namespace hh::sensors
