// SPDX-License-Identifier: MIT
#include "cage/current_plan.hpp"

#include <cmath>

#include <Eigen/LU>
#include <fmt/format.h>

#include "common/errors.hpp"

namespace hh::cage {
namespace {

std::string vec_text(const Eigen::Vector3d& v) {
  return fmt::format("[{:.3f}, {:.3f}, {:.3f}]", v.x(), v.y(), v.z());
}

CurrentPlan check(const CageConfig& config, CurrentPlan plan, const std::string& what) {
  for (const auto& axis : config.axes) {
    const double current = plan.currents_A(axis.index);
    const double step = axis.profile.current_step_A();
    if (axis.polarity == PolarityMethod::none && current < -0.5 * step)
      throw InputError(
          fmt::format("{}: axis {} needs {:+.4f} A, but its polarity is \"none\" ({}): it can only drive "
                      "positive current",
                      what, axis.name, current, axis.where_polarity));
    if (std::abs(current) > axis.max_current_A)
      throw InputError(fmt::format("{}: axis {} needs {:+.4f} A, beyond max_current_A = {} A ({})", what, axis.name,
                                   current, axis.max_current_A, axis.where_max_current));
    plan.quantised_currents_A(axis.index) = quantise_current(axis.profile, current);
    const double needed_V = std::abs(plan.quantised_currents_A(axis.index)) * axis.coil_resistance_ohm +
                            config.limits.compliance_margin_V;
    if (needed_V > axis.max_voltage_V + 1e-9)
      throw InputError(
          fmt::format("{}: axis {} needs {:+.4f} A, i.e. {:.2f} V of compliance ({:.4f} A × {} Ω + "
                      "compliance_margin_V = {} V), beyond max_voltage_V = {} V ({})",
                      what, axis.name, current, needed_V, std::abs(current), axis.coil_resistance_ohm,
                      config.limits.compliance_margin_V, axis.max_voltage_V, axis.where_max_voltage));
    plan.compliance_V(axis.index) = compliance_voltage(axis, config.limits, plan.quantised_currents_A(axis.index));
  }
  return plan;
}

}  // namespace

double quantise_current(const SupplyProfile& profile, double current_A) {
  return std::round(current_A * profile.current_scale) / profile.current_scale;
}

double compliance_voltage(const AxisConfig& axis, const CageLimits& limits, double current_A) {
  const double v = std::abs(current_A) * axis.coil_resistance_ohm + limits.compliance_margin_V;
  const double raw = std::ceil(v * axis.profile.voltage_scale - 1e-6);
  return std::min(raw / axis.profile.voltage_scale, axis.max_voltage_V);
}

CurrentPlan plan_field(const CageConfig& config, const Eigen::Vector3d& commanded_field_uT) {
  const std::string what = fmt::format("set point {} µT", vec_text(commanded_field_uT));
  if (!commanded_field_uT.allFinite()) throw InputError(what + ": not a finite field");
  if (commanded_field_uT.norm() > config.limits.max_field_uT)
    throw InputError(fmt::format("{}: |B| = {:.3f} µT exceeds max_field_uT = {} µT ({})", what,
                                 commanded_field_uT.norm(), config.limits.max_field_uT,
                                 config.limits.where.at("max_field_uT")));
  const Eigen::Vector3d ambient = config.ambient_uT();
  CurrentPlan plan;
  plan.commanded_field_uT = commanded_field_uT;
  plan.currents_A = config.coil_matrix_uT_per_A.partialPivLu().solve(commanded_field_uT - ambient);
  plan = check(config, plan, what);
  plan.predicted_field_uT = config.coil_matrix_uT_per_A * plan.quantised_currents_A + ambient;
  return plan;
}

CurrentPlan plan_currents(const CageConfig& config, const Eigen::Vector3d& currents_A) {
  const std::string what = fmt::format("currents {} A", vec_text(currents_A));
  if (!currents_A.allFinite()) throw InputError(what + ": not finite");
  CurrentPlan plan;
  plan.currents_A = currents_A;
  plan = check(config, plan, what);
  // The ambient may be unknown here (characterisation measures it): predict the coil part only when it is not.
  Eigen::Vector3d ambient = Eigen::Vector3d::Zero();
  if (config.given_ambient_uT) ambient = *config.given_ambient_uT;
  plan.predicted_field_uT = config.coil_matrix_uT_per_A * plan.quantised_currents_A + ambient;
  plan.commanded_field_uT = plan.predicted_field_uT;
  return plan;
}

}  // namespace hh::cage
