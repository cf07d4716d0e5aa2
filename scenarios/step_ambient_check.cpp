// SPDX-License-Identifier: MIT
// `kind = "ambient_check"`: the coils off, to measure the ambient field and its drift; once where the step
// stands, or (`every = N`) before the first set point, after every N and after the last.
#include "scenarios/scenario_steps.hpp"

namespace hh::scenarios {

void expand_ambient_check(const StepContext& c) {
  PlannedSetpoint off = c.planned(SetpointRole::ambient, Eigen::Vector3d::Zero(), c.timing);
  off.coils_off = true;
  if (c.step.has("every")) {
    if (c.ambient.every) c.step.fail("every", "only one ambient_check step may set 'every'");
    c.ambient.every = static_cast<int>(c.step.integer_in("every", 1, 1000000));
    c.ambient.off = off;
  } else {
    c.reserve("kind", 1, c.timing.settle_s + c.timing.dwell_s);
    c.out.push_back(off);
  }
}

void apply_ambient_schedule(const AmbientSchedule& schedule, std::vector<PlannedSetpoint>& setpoints) {
  if (!schedule.every) return;
  // Coils off before the first set point, after every N, and after the last: the drift is bracketed.
  const auto every = static_cast<std::size_t>(*schedule.every);
  std::vector<PlannedSetpoint> with;
  with.push_back(*schedule.off);
  for (std::size_t i = 0; i < setpoints.size(); ++i) {
    with.push_back(setpoints[i]);
    if ((i + 1) % every == 0 && i + 1 < setpoints.size()) with.push_back(*schedule.off);
  }
  with.push_back(*schedule.off);
  setpoints = std::move(with);
}

}  // namespace hh::scenarios
