// SPDX-License-Identifier: MIT
#pragma once
// One line of `harness doctor`, a Finding: a check, its outcome (pass / warn / fail), what was found, and for
// every warn and fail the fix in one sentence.
#include <string>
#include <string_view>
#include <vector>

namespace hh::doctor {

enum class Status { pass, warn, fail };
[[nodiscard]] std::string_view to_string(Status s);

struct Finding {
  std::string name;  // "supply x", "hidraw access", "coil resistance y"
  Status status = Status::pass;
  std::string detail;  // what was found
  std::string fix;     // one sentence; empty for a pass
};

[[nodiscard]] Finding pass(std::string name, std::string detail);
[[nodiscard]] Finding warn(std::string name, std::string detail, std::string fix);
[[nodiscard]] Finding fail(std::string name, std::string detail, std::string fix);

}  // namespace hh::doctor
