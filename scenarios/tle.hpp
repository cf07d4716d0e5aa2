// SPDX-License-Identifier: MIT
#pragma once
// NORAD two-line element sets (TLE), the mean elements SGP4 propagates (scenarios/sgp4.hpp), as CelesTrak and
// Space-Track publish them. The format is fixed-column (Hoots & Roehrich, Spacetrack Report #3, 1980, and
// CelesTrak's "NORAD Two-Line Element Set Format"); columns below are 1-based, as that description counts them:
//
//   1 NNNNNC NNNNNAAA NNNNN.NNNNNNNN +.NNNNNNNN +NNNNN-N +NNNNN-N N NNNNK
//   2 NNNNN NNN.NNNN NNN.NNNN NNNNNNN NNN.NNNN NNN.NNNN NN.NNNNNNNNRRRRRK
//
// Line 1: 3-7 catalogue number (or Alpha-5: a letter, I and O skipped, then 4 digits), 8 classification
// (U, C, S), 10-17 international designator (may be blank), 19-20 epoch year (57-99: 19xx, 00-56: 20xx),
// 21-32 epoch day of the year (1.0 = 1 January 00:00 UTC), 34-43 ṅ/2 (rev/day²), 45-52 n̈/6 (rev/day³,
// decimal point and power of ten implied: " 12345-6" = 0.12345e-6), 54-61 B* (1/Earth radii, same form),
// 63 ephemeris type (0 or blank), 65-68 element set number, 69 checksum.
// Line 2: 3-7 catalogue number (the same), 9-16 inclination (deg), 18-25 RAAN (deg), 27-33 eccentricity
// (decimal point implied), 35-42 argument of perigee (deg), 44-51 mean anomaly (deg), 53-63 mean motion
// (rev/day), 64-68 revolution number at the epoch, 69 checksum.
// The checksum is the sum of columns 1-68's digits, each '-' counting 1, modulo 10.
#include <chrono>
#include <filesystem>
#include <string>
#include <string_view>

namespace hh::scenarios {

struct Tle {
  std::string name;          // the title line before line 1, when there is one (trimmed), else empty
  std::string line1, line2;  // as read, 69 columns each
  int satellite_number = 0;  // Alpha-5 decoded: A0000 = 100000
  char classification = 'U';
  std::string international_designator;  // columns 10-17, trimmed; may be empty
  int epoch_year = 0;                    // four digits
  double epoch_day_of_year = 0;          // 1.0 = 1 January 00:00 UTC
  // The epoch exactly as written (the TLE's 1e-8 day is 864 µs, a whole number of nanoseconds).
  std::chrono::system_clock::time_point epoch_utc{};
  double mean_motion_dot_rev_day2 = 0;   // ṅ/2 as written
  double mean_motion_ddot_rev_day3 = 0;  // n̈/6 as written, power of ten applied
  double bstar_per_earth_radius = 0;     // B*, the drag term SGP4 uses
  int ephemeris_type = 0;
  int element_set_number = 0;
  double inclination_deg = 0;
  double raan_deg = 0;
  double eccentricity = 0;
  double arg_perigee_deg = 0;
  double mean_anomaly_deg = 0;
  double mean_motion_rev_day = 0;  // Kozai mean motion, as SGP4 takes it
  int revolution_number = 0;
};

// Reads one element set from its two lines. `where` prefixes every message ("--tle-lines", "orbit.tle:3").
// Throws hh::InputError naming the line and the columns at fault: a line that is not 69 columns (trailing
// blanks and a carriage return are dropped), a wrong line number, a character out of its column's format,
// a checksum that does not add up, catalogue numbers that differ between the lines, an epoch day outside its
// year, an angle outside its range, an eccentricity of 1 or more, a mean motion that is not > 0.
[[nodiscard]] Tle parse_tle(std::string_view line1, std::string_view line2, std::string_view where = "TLE");

// Reads text holding one element set: its two lines, or three with a title line first; blank lines and lines
// starting with '#' are skipped. Messages name `where` and the line of the text ("FILE:LINE: TLE line 2,
// ..."). Throws hh::InputError for anything else in the text (a second element set among it).
[[nodiscard]] Tle parse_tle_text(std::string_view text, std::string_view where);

// The same for a file (its name in every message).
[[nodiscard]] Tle read_tle_file(const std::filesystem::path& path);

// The checksum digit of a line (its first 68 columns): digits summed, '-' counted as 1, modulo 10.
[[nodiscard]] int tle_checksum(std::string_view line);

}  // namespace hh::scenarios
