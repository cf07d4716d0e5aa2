// SPDX-License-Identifier: MIT
#pragma once
// How much a recorded event matters: run.sqlite's events.severity and the report's events section.
#include <optional>
#include <string_view>

namespace hh {

enum class Severity { info, warning, error };
[[nodiscard]] const char* to_string(Severity severity);
[[nodiscard]] std::optional<Severity> parse_severity(std::string_view text);

}  // namespace hh
