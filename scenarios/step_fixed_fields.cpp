// SPDX-License-Identifier: MIT
// Steps that list their fields: null, setpoints, magnitude_steps, axis_sweeps. Every set point is a check.
#include "scenarios/scenario_steps.hpp"

namespace hh::scenarios {
namespace {
Eigen::Vector3d vec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }
}  // namespace

void expand_null(const StepContext& c) {
  c.reserve("kind", 1, c.timing.settle_s + c.timing.dwell_s);
  c.add(SetpointRole::check, Eigen::Vector3d::Zero());
}

void expand_setpoints(const StepContext& c) {
  const auto fields = c.step.vec3_list("fields_uT");
  c.reserve("fields_uT", static_cast<double>(fields.size()), c.timing.settle_s + c.timing.dwell_s);
  for (const auto& v : fields) c.add(SetpointRole::check, vec(v));
}

void expand_magnitude_steps(const StepContext& c) {
  const TomlSection& s = c.step;
  const Eigen::Vector3d d = vec(s.vec3("direction"));
  if (!(d.norm() > 0)) s.fail("direction", "must not be the zero vector");
  const std::vector<double> magnitudes = s.numbers("magnitudes_uT");
  c.reserve("magnitudes_uT", static_cast<double>(magnitudes.size()), c.timing.settle_s + c.timing.dwell_s);
  for (double m : magnitudes) c.add(SetpointRole::check, m * d.normalized());
}

void expand_axis_sweeps(const StepContext& c) {
  const TomlSection& s = c.step;
  const std::vector<double> magnitudes =
      s.has("magnitudes_uT") ? s.numbers("magnitudes_uT") : std::vector<double>{s.positive_number("magnitude_uT")};
  c.reserve(s.has("magnitudes_uT") ? "magnitudes_uT" : "magnitude_uT", 6.0 * static_cast<double>(magnitudes.size()),
            c.timing.settle_s + c.timing.dwell_s);
  for (double m : magnitudes)
    for (int axis = 0; axis < 3; ++axis)
      for (double sign : {1.0, -1.0}) c.add(SetpointRole::check, sign * m * Eigen::Vector3d::Unit(axis));
}

}  // namespace hh::scenarios
