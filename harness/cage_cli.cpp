// SPDX-License-Identifier: MIT
#include "harness/cage_cli.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <vector>

#include <fmt/format.h>

#include "common/echo.hpp"
#include "common/errors.hpp"
#include "runner/model_ambient.hpp"

namespace hh::cli {

cage::EventSink stderr_event_sink() {
  // fputs, not fmt::print: a closed stderr (`2>&1 | head`) must not throw out of the cage's safe stop.
  return [](const cage::CageEvent& e) {
    if (e.thrown) return;  // the error that follows says it; once is enough
    std::fputs(fmt::format("harness: [{}] {}: {}\n", cage::to_string(e.kind), e.source, e.message).c_str(), stderr);
    std::fflush(stderr);
  };
}

cage::CageConfig load_cage_with_ambient(const std::string& file) { return runner::load_cage_with_ambient(file); }

Eigen::Vector3d parse_vector3(std::string_view text, std::string_view option) {
  std::vector<double> values;
  std::string_view rest = text;
  while (true) {
    const auto comma = rest.find(',');
    std::string_view item = rest.substr(0, comma);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
    double v = 0;
    const auto [ptr, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
    if (item.empty() || ec != std::errc() || ptr != item.data() + item.size() || !std::isfinite(v))
      throw InputError(fmt::format("{} {}: {} is not a number (expected X,Y,Z)", option, echo(text), echo(item)));
    values.push_back(v);
    if (comma == std::string_view::npos) break;
    rest = rest.substr(comma + 1);
  }
  if (values.size() != 3)
    throw InputError(fmt::format("{} {}: expected 3 numbers X,Y,Z, got {}", option, echo(text), values.size()));
  return {values[0], values[1], values[2]};
}

std::string describe_readback(const cage::SupplyReadback& r) {
  return fmt::format("{:<3} set {:6.2f} V {:7.4f} A, out {:6.2f} V {:7.4f} A, {}{}, protection {}",
                     r.output_on ? "on" : "off", r.voltage_set_V, r.current_set_A, r.voltage_out_V, r.current_out_A,
                     to_string(r.regulation), r.regulation_inferred ? " (inferred)" : "", to_string(r.protection));
}

}  // namespace hh::cli
