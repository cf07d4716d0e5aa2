// SPDX-License-Identifier: MIT
#pragma once
// UTC timestamps as written in files: ISO-8601 with a Z suffix.
#include <chrono>
#include <string>

namespace hh {

// e.g. "2026-12-14T02:23:03.123Z" (millisecond precision).
[[nodiscard]] std::string utc_iso8601(std::chrono::system_clock::time_point t);
// e.g. "20261214T022303Z": for directory names.
[[nodiscard]] std::string utc_compact(std::chrono::system_clock::time_point t);

}  // namespace hh
