// SPDX-License-Identifier: MIT
#pragma once
// The one slew-limited ramp step, shared by the Cage's ramps (up, down, safe stop) and by `harness cage off`.
//
// A ramp moves a supply's current set point towards a goal one step per write. Each step is the distance the
// slew limit allows in one step interval, and never less than one step of the supply's set-point register: a
// step smaller than that would round back to where it started and the ramp would write the same value forever.
// The write then waits until the step is allowed by the slew limit since the previous write. With a
// configuration that passes check_slew (slew × interval ≥ the register step), every step therefore moves the
// set point by at least one register step per interval, and a ramp over ΔI amps ends after at most
// ΔI / register step writes.
#include "cage/cage_config.hpp"

namespace hh::cage {

struct RampStep {
  double next_A = 0;      // the set point to write next (== goal at the last step)
  double min_wait_s = 0;  // time that must have passed since the previous write before writing next_A
};

// Time between two writes of a ramp: the slowest axis's minimum query interval, and at least 50 ms.
[[nodiscard]] double ramp_interval_s(const CageConfig& config);

// The next step from `from_A` towards `goal_A` (both signed). from_A == goal_A: {goal_A, 0}.
[[nodiscard]] RampStep ramp_step(const SupplyProfile& profile, double slew_A_per_s, double interval_s, double from_A,
                                 double goal_A);

// Refuses (hh::InputError naming where max_slew_A_per_s is set, the axis and its supply's current step) a slew
// limit that moves less than one register step of some axis's supply per ramp interval.
void check_slew(const CageConfig& config);

}  // namespace hh::cage
