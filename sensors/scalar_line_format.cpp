// SPDX-License-Identifier: MIT
#include "sensors/scalar_line_format.hpp"

#include <charconv>
#include <cmath>
#include <vector>

#include <fmt/format.h>
#include <re2/re2.h>

#include "common/echo.hpp"
#include "common/errors.hpp"

namespace hh::sensors {
namespace {

bool is_separator(char c) { return c == ' ' || c == '\t' || c == ',' || c == ';' || c == '\r'; }

// The 1-based field `column` of the line, or an empty view.
std::string_view field(std::string_view line, int column) {
  int k = 0;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_separator(line[i])) ++i;
    if (i >= line.size()) break;
    const std::size_t start = i;
    while (i < line.size() && !is_separator(line[i])) ++i;
    if (++k == column) return line.substr(start, i - start);
  }
  return {};
}

}  // namespace

std::optional<double> parse_decimal(std::string_view text) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  // Digits, a sign, a point or an exponent only: from_chars alone would take "inf", "nan" and hex forms.
  if (text.empty() || text.find_first_not_of("0123456789+-.eE") != std::string_view::npos) return std::nullopt;
  double x = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x, std::chars_format::general);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(x)) return std::nullopt;
  return x;
}

ScalarLineParser::ScalarLineParser(ScalarLineFormat format) : format_(std::move(format)) {
  if (!format_.pattern) return;
  RE2::Options options;
  options.set_log_errors(false);
  options.set_max_mem(8 << 20);  // a pattern is a few dozen bytes; this bounds what a hostile one may build
  pattern_ = std::make_unique<re2::RE2>(*format_.pattern, options);
  if (!pattern_->ok())
    throw InputError(fmt::format("pattern={}: not a regular expression RE2 accepts ({})", echo(*format_.pattern),
                                 pattern_->error()));
  if (pattern_->NumberOfCapturingGroups() < 1)
    throw InputError(fmt::format("pattern={}: needs a group ( ) around the number", echo(*format_.pattern)));
}

ScalarLineParser::~ScalarLineParser() = default;
ScalarLineParser::ScalarLineParser(ScalarLineParser&&) noexcept = default;
ScalarLineParser& ScalarLineParser::operator=(ScalarLineParser&&) noexcept = default;

ScalarLine ScalarLineParser::parse(std::string_view line) const {
  ScalarLine out;
  std::optional<double> value;
  if (pattern_) {
    re2::StringPiece group;
    if (RE2::PartialMatch(re2::StringPiece(line.data(), line.size()), *pattern_, &group))
      value = parse_decimal(std::string_view(group.data(), group.size()));
  } else {
    value = parse_decimal(field(line, format_.column));
  }
  if (value) out.value_uT = *value * format_.uT_per_unit;
  if (format_.quality_column) out.quality = parse_decimal(field(line, *format_.quality_column));
  return out;
}

std::string ScalarLineParser::describe() const {
  return format_.pattern ? "pattern " + echo(*format_.pattern) : fmt::format("column {}", format_.column);
}

}  // namespace hh::sensors
