// SPDX-License-Identifier: MIT
#pragma once
// Which current a set point's commanded field is computed from: the supply's read-back where it resolves
// finer than the set point, else the set point; and the current uncertainty that choice implies (the
// resolution as a rectangular distribution, step/√12, GUM 4.3.7, plus the stated gain and offset accuracy).
#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "metrology/parameters.hpp"

namespace hh::metrology {

// One axis's supply. Steps in A (0 = unknown); accuracies as 1σ (see sigma_of_bound for a "±" spec).
struct SupplyAxis {
  double setpoint_step_A = 0;
  double readback_step_A = 0;
  bool has_readback = false;
  double setpoint_gain_sigma = 0, setpoint_offset_sigma_A = 0;  // accuracy of the output at a set point
  double readback_gain_sigma = 0, readback_offset_sigma_A = 0;  // accuracy of the read-back meter
  // The negative polarity's own offset at a set point. A read-back meters the current that flows, this offset
  // included, so it is no error of a read-back current.
  double setpoint_polarity_offset_sigma_A = 0;
};

struct CurrentChoice {
  std::array<bool, 3> use_readback{};                            // per axis
  Eigen::Vector3d resolution_sigma_A = Eigen::Vector3d::Zero();  // step/√12 of the chosen current
  Eigen::Vector3d gain_sigma = Eigen::Vector3d::Zero();
  Eigen::Vector3d offset_sigma_A = Eigen::Vector3d::Zero();
  Eigen::Vector3d polarity_offset_sigma_A = Eigen::Vector3d::Zero();  // of negative currents only
  std::string explanation;                                            // one sentence per axis, for the report
};

// Read-back on an axis that has one whose step is finer than the set-point step (an unknown set-point step
// counts as coarser than any known read-back step). Throws std::invalid_argument for negative or non-finite
// values.
[[nodiscard]] CurrentChoice choose_currents(const std::array<SupplyAxis, 3>& axes);

// Per axis, row a of `readback_A` where the choice says so, else row a of `setpoint_A` (3 x N each). Throws
// std::invalid_argument naming the set point and axis when a needed read-back is not finite.
[[nodiscard]] Samples select_currents(const Samples& setpoint_A, const Samples& readback_A,
                                      const CurrentChoice& choice);

// The step of recorded current values (A): the coarsest of 10 mA, 5 mA, 2 mA, 1 mA, 0.5 mA, ... 0.1 µA on whose
// grid every value lies (to 10⁻⁶ of the step); 0 (unknown) with fewer than two distinct values or when none
// holds (a meter without a grid). How the analysis learns what a read-back resolves: its register's scale is
// not in every profile, and values can only be finer than the grid they were recorded on.
[[nodiscard]] double observed_step_A(const std::vector<double>& values_A);

// 1σ of a quantity known to lie within ±bound (a rectangular distribution): bound/√3 (GUM 4.3.7).
[[nodiscard]] double sigma_of_bound(double bound);

}  // namespace hh::metrology
