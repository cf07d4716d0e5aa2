// SPDX-License-Identifier: MIT
// The TLE reader: the fields of a well-formed element set, and each kind of malformed line refused with the line
// and columns at fault.
#include "scenarios/tle.hpp"

#include <chrono>
#include <string>

#include <catch2/catch.hpp>

#include "common/errors.hpp"

using namespace hh::scenarios;
using Catch::Matchers::Contains;

namespace {
// An element set of an ISS-like orbit (tests/scenarios/independent/cubesats.tle).
const std::string kLine1 = "1 99900U 98067ZZ  25213.50000000  .00016717  00000-0  30057-3 0  9995";
const std::string kLine2 = "2 99900  51.6400 120.5000 0005000  90.0000 270.0000 15.50000000512342";

// `line` with its checksum made right again after an edit, so only the edit is at fault.
std::string resummed(std::string line) {
  line[68] = static_cast<char>('0' + tle_checksum(line));
  return line;
}
std::string edited(std::string line, std::size_t column, const std::string& text) {
  line.replace(column - 1, text.size(), text);
  return resummed(line);
}
}  // namespace

TEST_CASE("a TLE's fields are read from their columns, the epoch to the nanosecond", "[tle]") {
  const Tle t = parse_tle(kLine1, kLine2);
  CHECK(t.satellite_number == 99900);
  CHECK(t.classification == 'U');
  CHECK(t.international_designator == "98067ZZ");
  CHECK(t.epoch_year == 2025);
  CHECK(t.epoch_day_of_year == 213.5);
  using namespace std::chrono;
  // Day 213 of 2025 is 1 August; .5 of a day is noon.
  CHECK(t.epoch_utc == sys_days{year{2025} / August / 1} + hours{12});
  CHECK(t.mean_motion_dot_rev_day2 == 0.00016717);
  CHECK(t.mean_motion_ddot_rev_day3 == 0.0);
  CHECK(t.bstar_per_earth_radius == Approx(3.0057e-4).epsilon(1e-15));
  CHECK(t.element_set_number == 999);
  CHECK(t.inclination_deg == 51.64);
  CHECK(t.raan_deg == 120.5);
  CHECK(t.eccentricity == 0.0005);
  CHECK(t.arg_perigee_deg == 90.0);
  CHECK(t.mean_anomaly_deg == 270.0);
  CHECK(t.mean_motion_rev_day == 15.5);
  CHECK(t.revolution_number == 51234);
  CHECK(t.line1 == kLine1);

  // The day fraction's eight digits are exact: 1e-8 day = 864 µs.
  const Tle odd = parse_tle(edited(kLine1, 19, "25001.00000001"), kLine2);
  CHECK(odd.epoch_utc == sys_days{year{2025} / January / 1} + microseconds{864});
  // Years 57-99 are 19xx.
  CHECK(parse_tle(edited(kLine1, 19, "57"), kLine2).epoch_year == 1957);
  CHECK(parse_tle(edited(kLine1, 19, "56"), kLine2).epoch_year == 2056);
}

TEST_CASE("the implied-point fields: n̈/6 and B* are 0.NNNNN times a power of ten, signs included", "[tle]") {
  const Tle t = parse_tle(edited(edited(kLine1, 45, "-30915-6"), 54, "-13525-3"), kLine2);
  CHECK(t.mean_motion_ddot_rev_day3 == Approx(-0.30915e-6).epsilon(1e-14));
  CHECK(t.bstar_per_earth_radius == Approx(-0.13525e-3).epsilon(1e-14));
  CHECK(parse_tle(edited(kLine1, 34, "-.00000084"), kLine2).mean_motion_dot_rev_day2 == -0.00000084);
  CHECK(parse_tle(edited(kLine1, 54, " 12345+1"), kLine2).bstar_per_earth_radius == Approx(1.2345).epsilon(1e-15));
}

TEST_CASE("Alpha-5 catalogue numbers: a letter (I and O skipped) for the ten-thousands", "[tle]") {
  const Tle a = parse_tle(edited(kLine1, 3, "A0001"), edited(kLine2, 3, "A0001"));
  CHECK(a.satellite_number == 100001);
  CHECK(parse_tle(edited(kLine1, 3, "J0000"), edited(kLine2, 3, "J0000")).satellite_number == 180000);
  CHECK(parse_tle(edited(kLine1, 3, "P0000"), edited(kLine2, 3, "P0000")).satellite_number == 230000);
  CHECK(parse_tle(edited(kLine1, 3, "Z9999"), edited(kLine2, 3, "Z9999")).satellite_number == 339999);
  CHECK_THROWS_WITH(parse_tle(edited(kLine1, 3, "I0000"), edited(kLine2, 3, "I0000")),
                    Contains("skip the letters I"));
}

TEST_CASE("a malformed TLE is refused naming the line and the columns at fault", "[tle][hostile]") {
  struct Case {
    std::string line1, line2, expected;
  };
  const std::vector<Case> cases{
      {kLine1.substr(0, 68), kLine2, "TLE line 1: 68 columns, a TLE line has 69"},
      {kLine1, kLine2 + "0", "TLE line 2: 70 columns"},
      {edited(kLine1, 1, "3"), kLine2, "TLE line 1, column 1: the line number must be '1'"},
      {kLine2, kLine1, "TLE line 1, column 1: the line number must be '1', not '2'"},
      {kLine1.substr(0, 68) + "4", kLine2, "TLE line 1, column 69: checksum 4 does not match"},
      {kLine1, kLine2.substr(0, 68) + "3", "TLE line 2, column 69: checksum 3 does not match"},
      {kLine1, edited(kLine2, 3, "99901"), "TLE line 2, columns 3-7: catalogue number '99901' differs from line 1's"},
      {edited(kLine1, 8, "X"), kLine2, "TLE line 1, column 8: classification 'X' must be U, C or S"},
      {edited(kLine1, 18, "1"), kLine2, "TLE line 1, column 18: the separator must be ' '"},
      {edited(kLine1, 21, "367.00000000"), kLine2,
       "TLE line 1, columns 21-32: epoch day '367.00000000' is outside 2025"},
      {edited(kLine1, 21, "213,50000000"), kLine2,
       "TLE line 1, columns 21-32: epoch day '213,50000000' must be a number"},
      {edited(kLine1, 34, " 0.0001671"), kLine2, "TLE line 1, column 35"},
      {edited(kLine1, 54, " 3005.-3"), kLine2,
       "TLE line 1, columns 54-61: B* (drag term) ' 3005.-3' must be written as"},
      {edited(kLine1, 63, "X"), kLine2, "TLE line 1, column 63: ephemeris type 'X' must be a digit or blank"},
      {kLine1, edited(kLine2, 9, " 51.640x"), "TLE line 2, columns 9-16: inclination ' 51.640x' must be a number"},
      {kLine1, edited(kLine2, 9, "181.0000"), "TLE line 2, columns 9-16: inclination (deg) 181 is outside [0, 180]"},
      {kLine1, edited(kLine2, 18, "360.0000"),
       "TLE line 2, columns 18-25: right ascension of the ascending node (deg) 360"},
      {kLine1, edited(kLine2, 27, "0.00050"),
       "TLE line 2, columns 27-33: eccentricity '0.00050' must be seven digits"},
      {kLine1, edited(kLine2, 53, "15500000000"),
       "TLE line 2, columns 53-63: mean motion '15500000000' must be a number"},
      {kLine1, edited(kLine2, 53, " 0.00000000"), "TLE line 2, columns 53-63: mean motion must be > 0"},
      {kLine1, edited(kLine2, 64, "5123x"), "TLE line 2, columns 64-68: revolution number '5123x' must be digits"},
  };
  for (const Case& c : cases) {
    INFO(c.line1 << "\n" << c.line2);
    CHECK_THROWS_AS(parse_tle(c.line1, c.line2, "--tle-lines"), hh::InputError);
    CHECK_THROWS_WITH(parse_tle(c.line1, c.line2, "--tle-lines"), Contains("--tle-lines: " + c.expected));
  }
}

TEST_CASE("the checksum counts digits and minus signs of columns 1-68, modulo 10", "[tle]") {
  CHECK(tle_checksum(kLine1) == 5);
  CHECK(tle_checksum(kLine2) == 2);
  // One '-' counts 1, a '+' or a letter nothing.
  CHECK(tle_checksum(std::string(68, ' ') + "0") == 0);
  CHECK(tle_checksum("1-" + std::string(66, ' ')) == 2);
  CHECK(tle_checksum("1+A" + std::string(65, ' ')) == 1);
}

TEST_CASE("TLE text: a title line, comments and blank lines; anything else is refused with its line", "[tle]") {
  const Tle t = parse_tle_text("# from a catalogue\n\nISS-LIKE  \r\n" + kLine1 + "\r\n" + kLine2 + "\n", "iss.tle");
  CHECK(t.name == "ISS-LIKE");
  CHECK(t.satellite_number == 99900);
  CHECK(parse_tle_text("0 ISS-LIKE\n" + kLine1 + "\n" + kLine2, "x").name == "ISS-LIKE");  // Space-Track's title
  CHECK(parse_tle_text(kLine1 + "\n" + kLine2, "x").name.empty());

  CHECK_THROWS_WITH(parse_tle_text("", "e.tle"), Contains("e.tle: no TLE in it"));
  CHECK_THROWS_WITH(parse_tle_text(kLine1 + "\n", "a.tle"), Contains("a.tle:1: TLE line 2 missing"));
  CHECK_THROWS_WITH(parse_tle_text("NAME\nOTHER\n" + kLine1 + "\n" + kLine2, "b.tle"),
                    Contains("b.tle:1: TLE line 1 expected after the title line 'NAME'"));
  CHECK_THROWS_WITH(parse_tle_text(kLine1 + "\n" + kLine2 + "\n" + kLine1 + "\n" + kLine2, "c.tle"),
                    Contains("c.tle:3: more than one element set"));
  // The line of the text at fault, and the TLE line and columns.
  CHECK_THROWS_WITH(parse_tle_text("# c\n" + kLine1 + "\n\n" + kLine2.substr(0, 68) + "1", "d.tle"),
                    Contains("d.tle:4: TLE line 2, column 69: checksum 1"));
  CHECK_THROWS_WITH(parse_tle_text("# c\n" + edited(kLine1, 8, "Q") + "\n" + kLine2, "d.tle"),
                    Contains("d.tle:2: TLE line 1, column 8"));
}
