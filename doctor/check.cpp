// SPDX-License-Identifier: MIT
#include "doctor/check.hpp"

namespace hh::doctor {

std::string_view to_string(Status s) {
  switch (s) {
    case Status::pass:
      return "pass";
    case Status::warn:
      return "warn";
    default:
      return "fail";
  }
}

Finding pass(std::string name, std::string detail) { return {std::move(name), Status::pass, std::move(detail), {}}; }

Finding warn(std::string name, std::string detail, std::string fix) {
  return {std::move(name), Status::warn, std::move(detail), std::move(fix)};
}

Finding fail(std::string name, std::string detail, std::string fix) {
  return {std::move(name), Status::fail, std::move(detail), std::move(fix)};
}

}  // namespace hh::doctor
