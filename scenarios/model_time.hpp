// SPDX-License-Identifier: MIT
#pragma once
// Instants for the geomagnetic model and the orbit propagator: a UTC time point and the decimal year that the
// magnetic models take. The decimal year follows GeographicLib's Utility::fractionalyear (and NOAA's tools):
// year + (time since 1 January 00:00 UTC) / (length of that year), so 2025-08-01 is 2025 + 212/365.
// UT1 is taken equal to UTC and leap seconds are ignored (std::chrono::system_clock): both below 1 s.
#include <chrono>
#include <string>
#include <string_view>

namespace hh::scenarios {

struct ModelTime {
  double decimal_year = 0.0;
  std::chrono::system_clock::time_point utc{};
};

// Parses "2025.5" (decimal year), "2025-08-01" (a date, 00:00 UTC), "2025-08-01T12:00:00Z" or
// "2025-08-01T12:00:00.250Z" (date-time; "Z", "+HH:MM" or "-HH:MM" required; seconds optional).
// Throws hh::InputError naming the text when it is none of these, or not a real calendar date.
[[nodiscard]] ModelTime parse_time(std::string_view text);
[[nodiscard]] ModelTime time_from_utc(std::chrono::system_clock::time_point utc);
// Years 1 to 9999; throws hh::InputError otherwise.
[[nodiscard]] ModelTime time_from_decimal_year(double decimal_year);
[[nodiscard]] ModelTime time_now();
// `seconds` after `t` (negative: before).
[[nodiscard]] ModelTime time_after(const ModelTime& t, double seconds);

// "2025-08-01T12:00:00.000Z" (millisecond precision), as the harness writes times in files.
[[nodiscard]] std::string utc_text(const ModelTime& t);

}  // namespace hh::scenarios
