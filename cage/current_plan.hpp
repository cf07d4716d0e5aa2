// SPDX-License-Identifier: MIT
#pragma once
// Field -> currents: solve C·I = B_cmd − B_ambient and check every hardware limit of the configuration before
// anything is energised. Pure functions of the configuration, so a campaign can check all its set points
// before it connects to a supply.
#include <Eigen/Core>

#include "cage/cage_config.hpp"

namespace hh::cage {

struct CurrentPlan {
  Eigen::Vector3d commanded_field_uT = Eigen::Vector3d::Zero();
  Eigen::Vector3d currents_A = Eigen::Vector3d::Zero();            // exact solution, signed (+ = positive pair)
  Eigen::Vector3d quantised_currents_A = Eigen::Vector3d::Zero();  // what the set-point registers express
  Eigen::Vector3d compliance_V = Eigen::Vector3d::Zero();          // voltage set point: |I|·R + margin
  // C·I_quantised + ambient: the field the coil model predicts for the currents actually set. Score against this
  // rather than the commanded field: the difference is the supplies' set-point resolution.
  Eigen::Vector3d predicted_field_uT = Eigen::Vector3d::Zero();
};

// Throws hh::InputError naming the axis, the current (or voltage) it would need, the limit and where it is set.
[[nodiscard]] CurrentPlan plan_field(const CageConfig& config, const Eigen::Vector3d& commanded_field_uT);
// The same checks for currents given directly (characterisation drives current combinations).
[[nodiscard]] CurrentPlan plan_currents(const CageConfig& config, const Eigen::Vector3d& currents_A);

// Nearest current the supply's set-point register can express (signed).
[[nodiscard]] double quantise_current(const SupplyProfile& profile, double current_A);
// Voltage compliance for a current: |I|·R + margin, rounded up to the register step.
[[nodiscard]] double compliance_voltage(const AxisConfig& axis, const CageLimits& limits, double current_A);

}  // namespace hh::cage
