// SPDX-License-Identifier: MIT
// Attitude histories from files: the format, slerp between rows along the shorter arc, the span refused outside,
// and every malformed file refused with its line.
#include "scenarios/attitude_file.hpp"

#include <chrono>
#include <cmath>
#include <numbers>

#include <catch2/catch.hpp>

#include "common/errors.hpp"

using namespace hh::scenarios;
using Catch::Matchers::Contains;

namespace {
constexpr double deg = std::numbers::pi / 180;
Eigen::Quaterniond about_z(double angle_deg) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle_deg * deg, Eigen::Vector3d::UnitZ()));
}
const auto kStart = std::chrono::sys_days{std::chrono::year{2025} / std::chrono::August / 1};
}  // namespace

TEST_CASE("an attitude file is slerped between its rows, exactly at them", "[attitude-file]") {
  // 0 s: identity; 10 s: 90° about z; 20 s: 90° about z written as −q (the same attitude).
  const Eigen::Quaterniond q90 = about_z(90);
  const std::string text = "# ADCS run 42\nt_s,qw,qx,qy,qz,rate_x\n0, 1, 0, 0, 0, 0.1\n10," +
                           std::to_string(q90.w()) + ",0,0," + std::to_string(q90.z()) + ",0.1\n\n20," +
                           std::to_string(-q90.w()) + ",0,0," + std::to_string(-q90.z()) + "\n";
  const AttitudeHistory h = AttitudeHistory::parse(text, "adcs.csv");
  CHECK(h.rows() == 3);
  CHECK(h.time_base() == AttitudeHistory::TimeBase::since_start);
  CHECK(h.span_text() == "t_s 0 to 20 s");
  CHECK(h.at(0, kStart).angularDistance(Eigen::Quaterniond::Identity()) < 1e-12);
  CHECK(h.at(10, kStart).angularDistance(q90) < 1e-6);
  // Half way: 45° about z; a quarter: 22.5°.
  CHECK(h.at(5, kStart).angularDistance(about_z(45)) < 1e-6);
  CHECK(h.at(2.5, kStart).angularDistance(about_z(22.5)) < 1e-6);
  // Between q and −q nothing turns (the shorter arc), where a component-wise blend would pass through zero.
  CHECK(h.at(15, kStart).angularDistance(q90) < 1e-6);
  CHECK(h.at(20, kStart).angularDistance(q90) < 1e-6);
  // A body vector: +x of the body is ECI +y at 90°.
  CHECK((h.at(10, kStart) * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm() < 1e-6);
}

TEST_CASE("an attitude file outside its span is refused naming the time, never extrapolated", "[attitude-file]") {
  const AttitudeHistory h = AttitudeHistory::parse("t_s,qw,qx,qy,qz\n0,1,0,0,0\n600,1,0,0,0\n", "a.csv");
  CHECK_THROWS_WITH(h.at(610, kStart),
                    Contains("attitude file a.csv: the orbit's sample at t = 610 s "
                             "(2025-08-01T00:10:10.000Z) is outside the file's span, t_s 0 to 600 s"));
  CHECK_THROWS_AS(h.at(-1, kStart), hh::InputError);
  CHECK_NOTHROW(h.check_covers(kStart, 600, 10));
  CHECK_THROWS_WITH(h.check_covers(kStart, 605, 5), Contains("t = 605 s"));
  CHECK_THROWS_WITH(h.check_covers(kStart, 6000, 7), Contains("t = 602 s"));  // the first outside, 86 × 7
  CHECK_NOTHROW(h.check_covers(kStart, 609, 10));                             // the last sample is at 600 s
}

TEST_CASE("a utc attitude file is placed on the clock: the orbit's start may fall inside it", "[attitude-file]") {
  const AttitudeHistory h = AttitudeHistory::parse(
      "utc,qw,qx,qy,qz\n2025-08-01T00:00:00Z,1,0,0,0\n2025-08-01T00:01:40Z,0,0,0,1\n", "u.csv");
  CHECK(h.time_base() == AttitudeHistory::TimeBase::utc);
  CHECK(h.span_text() == "utc 2025-08-01T00:00:00.000Z to 2025-08-01T00:01:40.000Z");
  // An orbit starting 50 s into the file: its t = 0 is half way, 90° about z.
  const auto start = kStart + std::chrono::seconds(50);
  CHECK(h.at(0, start).angularDistance(about_z(90)) < 1e-9);
  CHECK(h.at(50, start).angularDistance(about_z(180)) < 1e-9);
  CHECK_THROWS_WITH(h.at(51, start), Contains("t = 51 s (2025-08-01T00:01:41.000Z)"));
  CHECK_THROWS_AS(h.at(-51, start), hh::InputError);
}

TEST_CASE("a malformed attitude file is refused with its file and line", "[attitude-file][hostile]") {
  const std::vector<std::pair<std::string, std::string>> cases{
      {"", "f.csv: empty"},
      {"time,qw,qx,qy,qz\n0,1,0,0,0\n", "f.csv:1: the header 'time,qw,qx,qy,qz' must begin t_s,qw,qx,qy,qz"},
      {"t_s,qx,qy,qz,qw\n0,0,0,0,1\n", "f.csv:1: the header"},
      {"t_s,qw,qx,qy,qz\n0,1,0,0,0\n", "f.csv: 1 row(s): at least two"},
      {"t_s,qw,qx,qy,qz\n0,1,0,0,0\n10,1,0,0\n", "f.csv:3: 4 fields, at least 5 expected"},
      {"t_s,qw,qx,qy,qz\n0,1,0,0,0\n10,1,0,x,0\n", "f.csv:3: qy 'x' is not a finite number"},
      {"t_s,qw,qx,qy,qz\n0,1,0,0,0\nnan,1,0,0,0\n", "f.csv:3: t_s 'nan' is not a finite number"},
      {"t_s,qw,qx,qy,qz\n# c\n0,1,0,0,0\n0,1,0,0,0\n", "f.csv:4: time 0 s is not after the row before"},
      {"t_s,qw,qx,qy,qz\n0,1,0,0,0\n10,1,1,0,0\n", "f.csv:3: quaternion [1, 1, 0, 0] has norm 1.41421, not 1"},
      {"utc,qw,qx,qy,qz\n2025-13-01T00:00:00Z,1,0,0,0\n", "f.csv:2: utc: "},
  };
  for (const auto& [text, expected] : cases) {
    INFO(text);
    CHECK_THROWS_AS(AttitudeHistory::parse(text, "f.csv"), hh::InputError);
    CHECK_THROWS_WITH(AttitudeHistory::parse(text, "f.csv"), Contains(expected));
  }
  CHECK_THROWS_WITH(AttitudeHistory::read("/nonexistent/adcs.csv"), Contains("/nonexistent/adcs.csv"));
}
