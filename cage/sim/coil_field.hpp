// SPDX-License-Identifier: MIT
#pragma once
// The field of real coil pairs away from the cage centre, by the Biot–Savart law for straight wire segments
// (a square loop is four of them, a circular loop a fine polygon): each sensor of a campaign sits at its own
// position and sees its own coil matrix, so two sensors a few centimetres apart do not see the same field.
#include <Eigen/Core>

namespace hh::cage::sim {

enum class CoilShape { square, circular };

// How the coil pairs are built, for the Biot–Savart field (what a scalar characterisation measures of them is
// cage::CoilConstantsAndAngles).
struct CoilPairLayout {
  CoilShape shape = CoilShape::square;
  Eigen::Vector3d size_m{1, 1, 1};                    // side (square) or diameter (circular) of the X, Y, Z pairs
  Eigen::Vector3d spacing_m{0.5445, 0.5445, 0.5445};  // distance between the two coils of each pair
};

// Field (T) of one turn carrying 1 A along the straight segment a→b, at p (exact for a finite segment).
[[nodiscard]] Eigen::Vector3d segment_field_T(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                              const Eigen::Vector3d& p);

// Field (T per A-turn) of a pair whose axis is the local z axis, coils at z = ±spacing/2, at local point p.
[[nodiscard]] Eigen::Vector3d pair_field_T(CoilShape shape, double size_m, double spacing_m,
                                           const Eigen::Vector3d& p);

// Column j: the field of pair j (axis along cage axis j) at position p (m, cage frame, from the centre),
// divided by that pair's axial field at the centre. Identity at p = 0.
[[nodiscard]] Eigen::Matrix3d relative_coil_field(const CoilPairLayout& geometry, const Eigen::Vector3d& p);

// The coil matrix a sensor at p sees: each column of the centre matrix C keeps its magnitude and direction
// (a non-orthogonal pair stays tilted) and takes on the pair's relative field at p.
[[nodiscard]] Eigen::Matrix3d coil_matrix_at(const Eigen::Matrix3d& centre_matrix, const CoilPairLayout& geometry,
                                             const Eigen::Vector3d& p);

}  // namespace hh::cage::sim
