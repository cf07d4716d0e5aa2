// SPDX-License-Identifier: MIT
#include "cage/ramp.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "cage/current_plan.hpp"
#include "common/errors.hpp"

namespace hh::cage {

double ramp_interval_s(const CageConfig& config) {
  double dt = 0.05;
  for (const auto& a : config.axes) dt = std::max(dt, a.min_query_interval_s);
  // The auxiliary supplies ramp with the same stride (the safe stop takes them down together with the coils).
  for (const auto& x : config.auxiliary)
    if (x.driver == AuxiliaryDriver::modbus_supply) dt = std::max(dt, x.supply.min_query_interval_s);
  return dt;
}

RampStep ramp_step(const SupplyProfile& profile, double slew_A_per_s, double interval_s, double from_A,
                   double goal_A) {
  const double diff = goal_A - from_A;
  if (diff == 0) return {goal_A, 0};
  const double direction = diff > 0 ? 1.0 : -1.0;
  const double register_step = profile.current_step_A();
  const double stride = std::max(slew_A_per_s * interval_s, register_step);
  double next = goal_A;
  if (std::abs(diff) > stride) {
    next = quantise_current(profile, from_A + direction * stride);
    // From a set point between register values the rounding can land back on (or behind) from_A.
    if ((next - from_A) * direction < register_step / 2)
      next = quantise_current(profile, from_A + direction * 1.5 * register_step);
    if ((next - goal_A) * direction > 0) next = goal_A;
  }
  return {next, std::abs(next - from_A) / slew_A_per_s};
}

void check_slew(const CageConfig& config) {
  const double slew = config.limits.max_slew_A_per_s;
  const double interval = ramp_interval_s(config);
  for (const auto& a : config.axes) {
    const double step = a.profile.current_step_A();
    if (slew * interval >= step * (1 - 1e-9)) continue;
    const auto where = config.limits.where.find("max_slew_A_per_s");
    throw InputError(fmt::format(
        "{}: key 'limits.max_slew_A_per_s': {} A/s moves {:.3g} A per ramp step of {} s, less than one current "
        "step of axis {}'s supply {} ({} A), so a ramp could not move within the limit; give at least {:.4g} A/s",
        where != config.limits.where.end() ? where->second : config.file, slew, slew * interval, interval, a.name,
        a.profile.name, step, step / interval));
  }
}

}  // namespace hh::cage
