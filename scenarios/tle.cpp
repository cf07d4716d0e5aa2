// SPDX-License-Identifier: MIT
#include "scenarios/tle.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <optional>
#include <vector>

#include <fmt/format.h>

#include "common/echo.hpp"
#include "common/errors.hpp"
#include "common/file_text.hpp"

namespace hh::scenarios {
namespace {

// One line being read: every message names the line and the 1-based columns at fault.
class TleLine {
 public:
  TleLine(std::string_view text, int number, std::string_view where) : text_(text), number_(number), where_(where) {}

  [[noreturn]] void fail(int first, int last, std::string_view message) const {
    const std::string columns =
        first == last ? fmt::format("column {}", first) : fmt::format("columns {}-{}", first, last);
    throw InputError(fmt::format("{}: TLE line {}, {}: {}", where_, number_, columns, message));
  }
  [[nodiscard]] char at(int column) const { return text_[static_cast<std::size_t>(column - 1)]; }
  [[nodiscard]] std::string_view field(int first, int last) const {
    return text_.substr(static_cast<std::size_t>(first - 1), static_cast<std::size_t>(last - first + 1));
  }
  [[nodiscard]] std::string shown(int first, int last) const { return echo(field(first, last)); }

  void expect(int column, char c, std::string_view what) const {
    if (at(column) != c) fail(column, column, fmt::format("{} must be '{}', not {}", what, c, shown(column, column)));
  }
  void blank(int column) const { expect(column, ' ', "the separator"); }

  // Digits, right-aligned (leading blanks allowed, at least one digit); `what` names the field.
  [[nodiscard]] int integer(int first, int last, std::string_view what, bool all_blank_is_zero = false) const {
    const std::string_view f = field(first, last);
    const std::size_t start = f.find_first_not_of(' ');
    if (start == std::string_view::npos) {
      if (all_blank_is_zero) return 0;
      fail(first, last, fmt::format("{} is blank", what));
    }
    for (std::size_t i = start; i < f.size(); ++i)
      if (f[i] < '0' || f[i] > '9')
        fail(first, last, fmt::format("{} {} must be digits (right-aligned)", what, shown(first, last)));
    int value = 0;
    std::from_chars(f.data() + start, f.data() + f.size(), value);
    return value;
  }

  // A fixed-point number "[blanks][digits].DDDD" with `decimals` digits after the point at a fixed column.
  [[nodiscard]] double fixed(int first, int last, int decimals, std::string_view what) const {
    const std::string_view f = field(first, last);
    const std::size_t point = f.size() - static_cast<std::size_t>(decimals) - 1;
    bool digits_before = false, leading = true;
    for (std::size_t i = 0; i < f.size(); ++i) {
      const char c = f[i];
      const bool ok = i == point ? c == '.' : (c >= '0' && c <= '9') || (leading && i < point && c == ' ');
      if (!ok)
        fail(first, last,
             fmt::format("{} {} must be a number written as {}", what, shown(first, last),
                         std::string(point, 'N') + '.' + std::string(static_cast<std::size_t>(decimals), 'N')));
      if (c != ' ') leading = false;
      if (i < point && c != ' ') digits_before = true;
    }
    const std::size_t start = f.find_first_not_of(' ');
    return parse(f.substr(start), first, last, what, digits_before);
  }

  // "[sign].NNNNNNNN" at a fixed column (ṅ/2): the sign is ' ', '+' or '-'.
  [[nodiscard]] double signed_fraction(int first, int last, std::string_view what) const {
    const char sign = at(first);
    if (sign != ' ' && sign != '+' && sign != '-')
      fail(first, first, fmt::format("{}: the sign must be ' ', '+' or '-', not {}", what, shown(first, first)));
    if (at(first + 1) != '.') fail(first + 1, first + 1, fmt::format("{}: '.' expected here", what));
    for (int c = first + 2; c <= last; ++c)
      if (at(c) < '0' || at(c) > '9')
        fail(first, last, fmt::format("{} {} must be digits after the point", what, shown(first, last)));
    const double v = parse(field(first + 1, last), first, last, what, true);
    return sign == '-' ? -v : v;
  }

  // "[sign]NNNNN[sign]N" (n̈/6, B*): ±0.NNNNN × 10^(±N), as the format implies the point and the power.
  [[nodiscard]] double exponential(int first, int last, std::string_view what) const {
    const char sign = at(first), exp_sign = at(last - 1);
    if (sign != ' ' && sign != '+' && sign != '-')
      fail(first, first, fmt::format("{}: the sign must be ' ', '+' or '-', not {}", what, shown(first, first)));
    for (int c = first + 1; c <= last - 2; ++c)
      if (at(c) < '0' || at(c) > '9')
        fail(first, last,
             fmt::format("{} {} must be written as ±NNNNN±N (0.NNNNN × 10^±N)", what, shown(first, last)));
    if (exp_sign != '+' && exp_sign != '-' && exp_sign != ' ')
      fail(last - 1, last - 1,
           fmt::format("{}: the exponent's sign must be '+' or '-', not {}", what, shown(last - 1, last - 1)));
    if (at(last) < '0' || at(last) > '9')
      fail(last, last, fmt::format("{}: the exponent {} must be a digit", what, shown(last, last)));
    char digits[8] = {'.'};  // ".NNNNN"
    const std::string_view d = field(first + 1, last - 2);
    std::copy(d.begin(), d.end(), digits + 1);
    const double mantissa = parse(std::string_view(digits, d.size() + 1), first, last, what, true);
    const int exponent = (exp_sign == '-' ? -1 : 1) * (at(last) - '0');
    return (sign == '-' ? -mantissa : mantissa) * std::pow(10.0, exponent);
  }

  [[nodiscard]] double parse(std::string_view text, int first, int last, std::string_view what, bool ok) const {
    double v = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (!ok || ec != std::errc{} || end != text.data() + text.size())
      fail(first, last, fmt::format("{} {} is not a number", what, shown(first, last)));
    return v;
  }

  void check_checksum() const {
    const char c = at(69);
    if (c < '0' || c > '9') fail(69, 69, fmt::format("the checksum {} must be a digit", shown(69, 69)));
    const int sum = tle_checksum(text_);
    if (sum != c - '0')
      fail(69, 69,
           fmt::format("checksum {} does not match the line, whose digits (and '-' as 1) sum to {} modulo 10 — "
                       "a mistyped or truncated line",
                       c, sum));
  }

  [[nodiscard]] int satellite_number() const {
    const char c0 = at(3);
    if (c0 >= 'A' && c0 <= 'Z') {  // Alpha-5: A = 10, ..., I and O skipped
      if (c0 == 'I' || c0 == 'O') fail(3, 3, "Alpha-5 catalogue numbers skip the letters I and O");
      for (int c = 4; c <= 7; ++c)
        if (at(c) < '0' || at(c) > '9') fail(3, 7, fmt::format("catalogue number {} is not a number", shown(3, 7)));
      const int letter = c0 - 'A' + 10 - (c0 > 'I') - (c0 > 'O');
      return letter * 10000 + integer(4, 7, "catalogue number");
    }
    return integer(3, 7, "catalogue number");
  }

 private:
  std::string_view text_;
  int number_;
  std::string_view where_;
};

// Drops a carriage return and trailing blanks; a line must then be exactly 69 columns.
std::string_view trimmed_line(std::string_view line) {
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) line.remove_suffix(1);
  return line;
}

bool leap(int y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }

std::chrono::system_clock::time_point start_of_year(int year) {
  using namespace std::chrono;
  return sys_days{std::chrono::year{year} / January / 1};
}

void check_range(const TleLine& l, int first, int last, double v, double lo, double hi, bool hi_inclusive,
                 std::string_view what) {
  if (!(v >= lo && (hi_inclusive ? v <= hi : v < hi)))
    l.fail(first, last, fmt::format("{} {} is outside [{}, {}{}", what, v, lo, hi, hi_inclusive ? "]" : ")"));
}

// Messages name `where1` for line 1's faults and `where2` for line 2's (two lines of one file: FILE:L1, FILE:L2).
Tle parse_lines(std::string_view line1_text, std::string_view where1, std::string_view line2_text,
                std::string_view where2);

}  // namespace

int tle_checksum(std::string_view line) {
  int sum = 0;
  for (std::size_t i = 0; i < std::min<std::size_t>(68, line.size()); ++i) {
    const char c = line[i];
    if (c >= '0' && c <= '9') sum += c - '0';
    if (c == '-') sum += 1;
  }
  return sum % 10;
}

Tle parse_tle(std::string_view line1, std::string_view line2, std::string_view where) {
  return parse_lines(line1, where, line2, where);
}

namespace {
Tle parse_lines(std::string_view line1_text, std::string_view where1, std::string_view line2_text,
                std::string_view where2) {
  Tle t;
  const std::string_view text[2] = {trimmed_line(line1_text), trimmed_line(line2_text)};
  const std::string_view where[2] = {where1, where2};
  for (int i = 0; i < 2; ++i) {
    const TleLine l(text[i], i + 1, where[i]);
    if (text[i].size() != 69)
      throw InputError(fmt::format("{}: TLE line {}: {} columns, a TLE line has 69: {}", where[i], i + 1,
                                   text[i].size(), echo(text[i])));
    if (l.at(1) != static_cast<char>('1' + i))
      l.fail(1, 1, fmt::format("the line number must be '{}', not {}", i + 1, l.shown(1, 1)));
    l.blank(2);
  }

  const TleLine l1(text[0], 1, where1);
  t.satellite_number = l1.satellite_number();
  t.classification = l1.at(8);
  if (t.classification != 'U' && t.classification != 'C' && t.classification != 'S')
    l1.fail(8, 8, fmt::format("classification {} must be U, C or S", l1.shown(8, 8)));
  l1.blank(9);
  for (int c = 10; c <= 17; ++c) {
    const char ch = l1.at(c);
    if (!(ch == ' ' || (ch >= '0' && ch <= '9') || (ch >= 'A' && ch <= 'Z')))
      l1.fail(
          10, 17,
          fmt::format("international designator {} must be YYNNNPPP (digits, letters) or blank", l1.shown(10, 17)));
  }
  {
    const std::string_view d = l1.field(10, 17);
    const std::size_t a = d.find_first_not_of(' '), b = d.find_last_not_of(' ');
    t.international_designator = a == std::string_view::npos ? "" : std::string(d.substr(a, b - a + 1));
  }
  l1.blank(18);
  const int yy = l1.integer(19, 20, "epoch year");
  if (l1.at(19) == ' ') l1.fail(19, 20, "the epoch year must be two digits");
  t.epoch_year = yy < 57 ? 2000 + yy : 1900 + yy;
  const double day = l1.fixed(21, 32, 8, "epoch day");
  const int days_in_year = leap(t.epoch_year) ? 366 : 365;
  if (!(day >= 1.0 && day < days_in_year + 1.0))
    l1.fail(21, 32,
            fmt::format("epoch day {} is outside {} (day 1.0 is 1 January 00:00 UTC, {} days)", l1.shown(21, 32),
                        t.epoch_year, days_in_year));
  t.epoch_day_of_year = day;
  {
    // Exact: the whole days and the eight digits of the fraction, each 1e-8 day = 864 000 ns.
    const int whole = l1.integer(21, 23, "epoch day");
    const int fraction = l1.integer(25, 32, "epoch day fraction");
    t.epoch_utc = start_of_year(t.epoch_year) + std::chrono::days(whole - 1) +
                  std::chrono::nanoseconds(static_cast<std::int64_t>(fraction) * 864'000);
  }
  l1.blank(33);
  t.mean_motion_dot_rev_day2 = l1.signed_fraction(34, 43, "ṅ/2 (first derivative of the mean motion)");
  l1.blank(44);
  t.mean_motion_ddot_rev_day3 = l1.exponential(45, 52, "n̈/6 (second derivative of the mean motion)");
  l1.blank(53);
  t.bstar_per_earth_radius = l1.exponential(54, 61, "B* (drag term)");
  l1.blank(62);
  if (l1.at(63) != ' ' && (l1.at(63) < '0' || l1.at(63) > '9'))
    l1.fail(63, 63, fmt::format("ephemeris type {} must be a digit or blank", l1.shown(63, 63)));
  t.ephemeris_type = l1.at(63) == ' ' ? 0 : l1.at(63) - '0';
  l1.blank(64);
  t.element_set_number = l1.integer(65, 68, "element set number", true);
  l1.check_checksum();

  const TleLine l2(text[1], 2, where2);
  const int number2 = l2.satellite_number();
  if (number2 != t.satellite_number)
    l2.fail(3, 7,
            fmt::format("catalogue number {} differs from line 1's {}: the lines are of two satellites",
                        l2.shown(3, 7), l1.shown(3, 7)));
  l2.blank(8);
  t.inclination_deg = l2.fixed(9, 16, 4, "inclination");
  check_range(l2, 9, 16, t.inclination_deg, 0, 180, true, "inclination (deg)");
  l2.blank(17);
  t.raan_deg = l2.fixed(18, 25, 4, "right ascension of the ascending node");
  check_range(l2, 18, 25, t.raan_deg, 0, 360, false, "right ascension of the ascending node (deg)");
  l2.blank(26);
  for (int c = 27; c <= 33; ++c)
    if (l2.at(c) < '0' || l2.at(c) > '9')
      l2.fail(
          27, 33,
          fmt::format("eccentricity {} must be seven digits (a leading decimal point implied)", l2.shown(27, 33)));
  t.eccentricity = l2.parse("0." + std::string(l2.field(27, 33)), 27, 33, "eccentricity", true);
  l2.blank(34);
  t.arg_perigee_deg = l2.fixed(35, 42, 4, "argument of perigee");
  check_range(l2, 35, 42, t.arg_perigee_deg, 0, 360, false, "argument of perigee (deg)");
  l2.blank(43);
  t.mean_anomaly_deg = l2.fixed(44, 51, 4, "mean anomaly");
  check_range(l2, 44, 51, t.mean_anomaly_deg, 0, 360, false, "mean anomaly (deg)");
  l2.blank(52);
  t.mean_motion_rev_day = l2.fixed(53, 63, 8, "mean motion");
  if (!(t.mean_motion_rev_day > 0)) l2.fail(53, 63, "mean motion must be > 0 rev/day");
  t.revolution_number = l2.integer(64, 68, "revolution number", true);
  l2.check_checksum();

  t.line1 = std::string(text[0]);
  t.line2 = std::string(text[1]);
  return t;
}
}  // namespace

Tle parse_tle_text(std::string_view text, std::string_view where) {
  struct Numbered {
    int number;
    std::string_view text;
  };
  std::vector<Numbered> lines;
  int number = 0;
  for (std::size_t start = 0; start <= text.size();) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    ++number;
    const std::string_view line = trimmed_line(text.substr(start, end - start));
    const std::size_t first = line.find_first_not_of(" \t");
    if (first != std::string_view::npos && line[first] != '#') lines.push_back({number, line});
    start = end + 1;
  }
  auto at_line = [&](int n) { return fmt::format("{}:{}", where, n); };
  if (lines.empty()) throw InputError(fmt::format("{}: no TLE in it (two lines, '1 ...' and '2 ...')", where));
  std::size_t first = 0;
  std::string name;
  if (lines[0].text.substr(0, 2) != "1 ") {
    // A title line ("ISS (ZARYA)", or "0 ISS (ZARYA)" as Space-Track writes it).
    std::string_view n = lines[0].text;
    if (n.substr(0, 2) == "0 ") n.remove_prefix(2);
    name = std::string(
        n.substr(n.find_first_not_of(' ') == std::string_view::npos ? n.size() : n.find_first_not_of(' ')));
    first = 1;
    if (lines.size() < 2 || lines[1].text.substr(0, 2) != "1 ")
      throw InputError(fmt::format("{}: TLE line 1 expected after the title line {}", at_line(lines[0].number),
                                   echo(lines[0].text)));
  }
  if (lines.size() < first + 2)
    throw InputError(fmt::format("{}: TLE line 2 missing after line 1", at_line(lines[first].number)));
  if (lines.size() > first + 2)
    throw InputError(
        fmt::format("{}: more than one element set (or a stray line): give one TLE, its title line "
                    "optional",
                    at_line(lines[first + 2].number)));
  Tle t = parse_lines(lines[first].text, at_line(lines[first].number), lines[first + 1].text,
                      at_line(lines[first + 1].number));
  t.name = name;
  return t;
}

Tle read_tle_file(const std::filesystem::path& path) {
  return parse_tle_text(read_text_file(path, "TLE file", 1u << 20), path.string());
}

}  // namespace hh::scenarios
