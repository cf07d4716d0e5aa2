// SPDX-License-Identifier: MIT
#pragma once
// Directions for a sphere sweep: the Fibonacci lattice (near-uniform for any n), the hold-out subset spread
// evenly over it, and a visiting order that keeps the slew between consecutive set points small.
#include <vector>

#include <Eigen/Core>

namespace hh::scenarios {

// n unit vectors; point i at z = 1 − (2i + 1)/n, longitude i·π(3 − √5).
[[nodiscard]] std::vector<Eigen::Vector3d> fibonacci_lattice(int n);

// Which of n lattice points are held out: fraction f of them, every (1/f)-th along the lattice's spiral, so the
// hold-out set is itself spread over the whole sphere. Exactly round(f·n) points.
[[nodiscard]] std::vector<bool> holdout_mask(int n, double fraction);

// A visiting order: greedy nearest neighbour from +z down through the even lattice points, then back up through
// the odd ones. Consecutive directions are close, so the coil currents change little between set points
// (small slew, short settling), and each region of the sphere is visited once early and once late, so a slow
// drift of the ambient does not line up with one axis.
//
// passes > 2: the lattice split into that many subsets, each itself spread over the sphere (point i goes to pass
// i mod passes; a count that shares no factor with the hold-out spacing spreads the hold-outs over the passes),
// visited one after the other, each by a greedy tour from where the last one ended: every region of the sphere is
// then visited `passes` times over the sweep, so the direction is not a function of time (a warm-up that ties the
// temperature to time then does not tie it to the direction: the temperature coefficients are determined).
[[nodiscard]] std::vector<int> low_slew_order(const std::vector<Eigen::Vector3d>& directions, int passes = 2);

}  // namespace hh::scenarios
