// SPDX-License-Identifier: MIT
#pragma once
// A sensor's or a run's verdict (results.json's verdict, the report's banner).
#include <optional>
#include <string_view>

namespace hh {

enum class Verdict {
  pass,
  fail,
  incomplete,     // the run did not complete: never a pass
  no_thresholds,  // "no thresholds": nothing to judge against
};
[[nodiscard]] const char* to_string(Verdict verdict);
[[nodiscard]] std::optional<Verdict> parse_verdict(std::string_view text);

}  // namespace hh
