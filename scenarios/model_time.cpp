// SPDX-License-Identifier: MIT
#include "scenarios/model_time.hpp"

#include <charconv>
#include <cmath>
#include <optional>

#include <fmt/format.h>

#include "common/echo.hpp"
#include "common/errors.hpp"
#include "common/time_format.hpp"

namespace hh::scenarios {
namespace {
using namespace std::chrono;
using Clock = system_clock;

// The years a time may fall in: system_clock counts nanoseconds in 64 bits, 1677-09-21 to 2262-04-11; a date
// beyond overflowed the conversion (undefined behaviour, a fuzz finding). Every magnetic model is centuries
// inside this range.
constexpr int kFirstYear = 1900;
constexpr int kEndYear = 2200;  // exclusive

[[noreturn]] void bad_time(std::string_view text, std::string_view why) {
  throw InputError(
      fmt::format("time {}: {} (expected a decimal year such as 2025.5, a date such as 2025-08-01, "
                  "or a UTC date-time such as 2025-08-01T12:00:00Z)",
                  echo(text), why));
}

// Reads exactly `width` decimal digits at `pos`.
std::optional<int> digits(std::string_view s, std::size_t pos, std::size_t width) {
  if (pos + width > s.size()) return std::nullopt;
  int value = 0;
  for (std::size_t i = pos; i < pos + width; ++i) {
    if (s[i] < '0' || s[i] > '9') return std::nullopt;
    value = value * 10 + (s[i] - '0');
  }
  return value;
}

// Start of the year of `y` and its length.
struct YearSpan {
  sys_days start;
  duration<double> length;
};
YearSpan year_span(year y) {
  const sys_days start{y / January / 1};
  const sys_days next{(y + years{1}) / January / 1};
  return {start, duration<double>(next - start)};
}

ModelTime parse_date_time(std::string_view text) {
  const auto y = digits(text, 0, 4);
  const auto mo = digits(text, 5, 2);
  const auto d = digits(text, 8, 2);
  if (!y || !mo || !d || text.size() < 10 || text[4] != '-' || text[7] != '-') bad_time(text, "not YYYY-MM-DD");
  if (*y < kFirstYear || *y >= kEndYear)
    bad_time(text, fmt::format("the year must be within {} to {}", kFirstYear, kEndYear - 1));
  const year_month_day date{year{*y}, month{static_cast<unsigned>(*mo)}, day{static_cast<unsigned>(*d)}};
  if (!date.ok()) bad_time(text, "no such calendar date");
  Clock::time_point utc = sys_days{date};
  if (text.size() == 10) return time_from_utc(utc);

  if (text[10] != 'T') bad_time(text, "a time of day must follow 'T'");
  const auto hh = digits(text, 11, 2);
  const auto mm = digits(text, 14, 2);
  if (!hh || !mm || text.size() < 16 || text[13] != ':') bad_time(text, "the time of day must be HH:MM or HH:MM:SS");
  if (*hh > 23 || *mm > 59) bad_time(text, "hour or minute out of range");
  duration<double> seconds_of_day = hours{*hh} + minutes{*mm};
  std::size_t pos = 16;
  if (pos < text.size() && text[pos] == ':') {
    const auto ss = digits(text, pos + 1, 2);
    if (!ss || *ss > 59) bad_time(text, "seconds must be 00 to 59");
    pos += 3;
    double fraction = 0.0;
    if (pos < text.size() && text[pos] == '.') {
      double scale = 0.1;
      std::size_t end = pos + 1;
      for (; end < text.size() && text[end] >= '0' && text[end] <= '9'; ++end, scale *= 0.1)
        fraction += (text[end] - '0') * scale;
      if (end == pos + 1) bad_time(text, "digits must follow the decimal point");
      pos = end;
    }
    seconds_of_day += duration<double>(*ss + fraction);
  }
  // The zone: Z or an explicit offset. A bare local time would be ambiguous.
  duration<double> offset{0};
  if (pos == text.size()) bad_time(text, "a date-time must end in Z (UTC) or an offset such as +00:00");
  if (text[pos] == 'Z' && pos + 1 == text.size()) {
    // UTC
  } else if ((text[pos] == '+' || text[pos] == '-') && pos + 6 == text.size() && text[pos + 3] == ':') {
    const auto oh = digits(text, pos + 1, 2);
    const auto om = digits(text, pos + 4, 2);
    if (!oh || !om || *oh > 23 || *om > 59) bad_time(text, "bad UTC offset");
    offset = hours{*oh} + minutes{*om};
    if (text[pos] == '-') offset = -offset;
  } else {
    bad_time(text, "a date-time must end in Z (UTC) or an offset such as +00:00");
  }
  utc += round<Clock::duration>(seconds_of_day - offset);
  return time_from_utc(utc);
}

}  // namespace

ModelTime time_from_utc(Clock::time_point utc) {
  const year y = year_month_day{floor<days>(utc)}.year();
  const YearSpan span = year_span(y);
  const double fraction = duration<double>(utc - span.start) / span.length;
  return {static_cast<int>(y) + fraction, utc};
}

ModelTime time_from_decimal_year(double decimal_year) {
  if (!(decimal_year >= kFirstYear && decimal_year < kEndYear))
    throw InputError(
        fmt::format("decimal year {} is outside the years {} to {}", decimal_year, kFirstYear, kEndYear - 1));
  const double whole = std::floor(decimal_year);
  const YearSpan span = year_span(year{static_cast<int>(whole)});
  const auto utc = span.start + round<Clock::duration>((decimal_year - whole) * span.length);
  return {decimal_year, utc};
}

ModelTime parse_time(std::string_view text) {
  if (text.empty()) bad_time(text, "empty");
  if (text.size() >= 5 && text[4] == '-' && digits(text, 0, 4)) return parse_date_time(text);
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc{} || end != text.data() + text.size()) bad_time(text, "not a number or a date");
  if (!std::isfinite(value)) bad_time(text, "not a finite number");
  if (!(value >= kFirstYear && value < kEndYear))
    bad_time(text, fmt::format("a decimal year must be within the years {} to {}", kFirstYear, kEndYear - 1));
  return time_from_decimal_year(value);
}

ModelTime time_now() { return time_from_utc(Clock::now()); }

ModelTime time_after(const ModelTime& t, double seconds) {
  return time_from_utc(t.utc + round<Clock::duration>(duration<double>(seconds)));
}

std::string utc_text(const ModelTime& t) { return utc_iso8601(t.utc); }

}  // namespace hh::scenarios
