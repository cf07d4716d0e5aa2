// SPDX-License-Identifier: MIT
#include "reports/report_ids.hpp"

#include <fmt/format.h>

namespace hh::reports {

std::string id_safe(std::string_view name) {
  std::string out;
  out.reserve(name.size());
  for (const char ch : name) {
    const auto c = static_cast<unsigned char>(ch);
    const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-';
    if (keep)
      out += ch;
    else
      out += fmt::format("_{:02X}", c);
  }
  return out;
}

std::string section_id(std::string_view prefix, std::string_view sensor_name) {
  return std::string(prefix) + "-" + id_safe(sensor_name);
}

}  // namespace hh::reports
