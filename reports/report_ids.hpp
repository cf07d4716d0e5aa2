// SPDX-License-Identifier: MIT
#pragma once
// Stable element ids of the report's sections (docs/report.md): "verdict", "provenance", "events", and per
// sensor "<prefix>-<name>" with the name as the scenario spells it. An id must not hold spaces and is best kept
// to ASCII letters, digits and '-', so every other byte of the name (UTF-8 bytes included, and '_' itself) is
// written as '_' and two upper-case hex digits: "rm 3100" becomes "sensor-rm_203100". The mapping is one to
// one, so two sensors never share an id.
#include <string>
#include <string_view>

namespace hh::reports {

[[nodiscard]] std::string id_safe(std::string_view name);
[[nodiscard]] std::string section_id(std::string_view prefix, std::string_view sensor_name);

}  // namespace hh::reports
