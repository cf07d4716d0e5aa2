// SPDX-License-Identifier: MIT
#include "scenarios/model_time.hpp"

#include <chrono>

#include <catch2/catch.hpp>

#include "common/errors.hpp"

using namespace hh::scenarios;
using Catch::Matchers::Contains;

TEST_CASE("a date is midnight UTC and its decimal year counts days of that year", "[time]") {
  const ModelTime t = parse_time("2025-08-01");
  // 1 August is day 213 of 2025: 212 whole days have passed (GeographicLib's fractionalyear gives the same).
  CHECK(t.decimal_year == Approx(2025.0 + 212.0 / 365.0).epsilon(1e-15));
  CHECK(utc_text(t) == "2025-08-01T00:00:00.000Z");
}

TEST_CASE("a date-time adds the fraction of the day, leap years have 366 days", "[time]") {
  CHECK(parse_time("2025-08-01T12:00:00Z").decimal_year == Approx(2025.0 + 212.5 / 365.0).epsilon(1e-15));
  CHECK(parse_time("2028-12-31T12:00:00Z").decimal_year == Approx(2028.0 + 365.5 / 366.0).epsilon(1e-15));
  CHECK(parse_time("2024-02-29").decimal_year == Approx(2024.0 + 59.0 / 366.0).epsilon(1e-15));
  CHECK(parse_time("2025-01-01T00:00Z").decimal_year == 2025.0);
}

TEST_CASE("offsets and fractional seconds convert to UTC", "[time]") {
  CHECK(parse_time("2025-08-01T14:30:00+02:30").utc == parse_time("2025-08-01T12:00:00Z").utc);
  CHECK(parse_time("2025-07-31T21:00:00-03:00").utc == parse_time("2025-08-01T00:00:00Z").utc);
  CHECK(utc_text(parse_time("2025-08-01T12:00:00.250Z")) == "2025-08-01T12:00:00.250Z");
}

TEST_CASE("a decimal year maps to the UTC instant of the same fraction of the year", "[time]") {
  const ModelTime t = parse_time("2025.5");
  CHECK(t.decimal_year == 2025.5);
  // Half of 365 days is 182.5 days after 1 January: 2 July, 12:00.
  CHECK(utc_text(t) == "2025-07-02T12:00:00.000Z");
  CHECK(parse_time("2025").decimal_year == 2025.0);
  CHECK(utc_text(parse_time("2025")) == "2025-01-01T00:00:00.000Z");
}

TEST_CASE("decimal year and UTC round-trip", "[time]") {
  for (const char* text : {"2025-03-15T06:07:08.5Z", "2028-02-29T23:59:59Z", "2029-12-31T23:59:59.999Z"}) {
    const ModelTime t = parse_time(text);
    const ModelTime back = time_from_decimal_year(t.decimal_year);
    CHECK(std::chrono::abs(back.utc - t.utc) < std::chrono::microseconds(10));
  }
}

TEST_CASE("time_after moves the instant and recomputes the decimal year", "[time]") {
  const ModelTime t = time_after(parse_time("2025-12-31T23:59:00Z"), 120.0);
  CHECK(utc_text(t) == "2026-01-01T00:01:00.000Z");
  CHECK(t.decimal_year == Approx(2026.0 + 60.0 / (365.0 * 86400.0)).epsilon(1e-15));
}

TEST_CASE("malformed or impossible times are refused, naming the text", "[time]") {
  for (const char* text :
       {"", "abc", "2025.5x", "nan", "inf", "1e9", "-2025", "2025-13-01", "2025-02-29", "2025-8-1",
        "2025-08-01T25:00:00Z", "2025-08-01T12:60:00Z", "2025-08-01T12:00:00", "2025-08-01 12:00:00Z",
        "2025-08-01T12:00:00Z ", "2025-08-01T12Z", "2025-08-01T12:00:00.Z", "2025-08-01T12:00:00+2:00"}) {
    INFO(text);
    REQUIRE_THROWS_AS(parse_time(text), hh::InputError);
    CHECK_THROWS_WITH(parse_time(text), Contains(std::string("'") + text + "'"));
  }
  CHECK_THROWS_WITH(parse_time("2025-02-29"), Contains("no such calendar date"));
  CHECK_THROWS_WITH(parse_time("2025-08-01T12:00:00"), Contains("must end in Z"));
}

TEST_CASE("times beyond the clock's range are refused, not overflowed", "[time][fuzz]") {
  // fuzz/corpus/scenario/orbit_epoch_3026.toml (a libFuzzer finding): epoch = "3026-12-01T00:00:00Z" overflowed
  // the nanosecond count of system_clock (signed overflow, undefined; UBSan), and so did a decimal year of 5000.
  for (const char* text : {"3026-12-01T00:00:00Z", "2262-05-01", "1677-01-01", "0001-01-01", "9999-12-31"}) {
    INFO(text);
    CHECK_THROWS_WITH(parse_time(text), Contains("the year must be within 1900 to 2199"));
  }
  CHECK_THROWS_WITH(parse_time("5000.5"), Contains("within the years 1900 to 2199"));
  CHECK_THROWS_AS(time_from_decimal_year(2200.0), hh::InputError);
  CHECK_THROWS_AS(time_from_decimal_year(1899.99), hh::InputError);
  CHECK(parse_time("1900-01-01").decimal_year == 1900.0);
  CHECK(parse_time("2199-12-31T23:59:59Z").decimal_year == Approx(2200.0).epsilon(1e-7));
  CHECK(parse_time("2199.5").decimal_year == 2199.5);
}
