// SPDX-License-Identifier: MIT
#include "cage/sim/coil_field.hpp"

#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

namespace hh::cage::sim {
namespace {
constexpr double mu0_over_4pi = 1e-7;
constexpr int circle_segments = 720;  // polygon error ~(π/720)²/6 ≈ 3e-6 of the field, and it cancels in ratios

Eigen::Vector3d loop_field_T(CoilShape shape, double size_m, double z0, const Eigen::Vector3d& p) {
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  const double h = size_m / 2;
  if (shape == CoilShape::square) {
    const Eigen::Vector3d c[4] = {{h, h, z0}, {-h, h, z0}, {-h, -h, z0}, {h, -h, z0}};
    for (int k = 0; k < 4; ++k) b += segment_field_T(c[k], c[(k + 1) % 4], p);
  } else {
    auto point = [&](int k) {
      const double phi = 2 * std::numbers::pi * k / circle_segments;
      return Eigen::Vector3d(h * std::cos(phi), h * std::sin(phi), z0);
    };
    for (int k = 0; k < circle_segments; ++k) b += segment_field_T(point(k), point(k + 1), p);
  }
  return b;
}

// Pair j's local frame (its axis is local z) from the cage frame: a cyclic permutation of the axes.
Eigen::Vector3d to_local(int j, const Eigen::Vector3d& p) { return {p((j + 1) % 3), p((j + 2) % 3), p(j)}; }
Eigen::Vector3d to_cage(int j, const Eigen::Vector3d& l) {
  Eigen::Vector3d c;
  c(j) = l(2);
  c((j + 1) % 3) = l(0);
  c((j + 2) % 3) = l(1);
  return c;
}
}  // namespace

Eigen::Vector3d segment_field_T(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& p) {
  // Hanson & Hirshman, Phys. Plasmas 9 (2002) 4410, eq. 8: B = μ0 I/4π · (a'×b')(|a'|+|b'|) /
  // (|a'||b'|(|a'||b'| + a'·b')), with a' = a − p, b' = b − p.
  const Eigen::Vector3d ra = a - p, rb = b - p;
  const double na = ra.norm(), nb = rb.norm();
  const double denominator = na * nb * (na * nb + ra.dot(rb));
  if (denominator <= 0) return Eigen::Vector3d::Zero();  // on the wire
  return mu0_over_4pi * ra.cross(rb) * (na + nb) / denominator;
}

Eigen::Vector3d pair_field_T(CoilShape shape, double size_m, double spacing_m, const Eigen::Vector3d& p) {
  return loop_field_T(shape, size_m, spacing_m / 2, p) + loop_field_T(shape, size_m, -spacing_m / 2, p);
}

Eigen::Matrix3d relative_coil_field(const CoilPairLayout& g, const Eigen::Vector3d& p) {
  Eigen::Matrix3d m;
  for (int j = 0; j < 3; ++j) {
    const double centre = pair_field_T(g.shape, g.size_m(j), g.spacing_m(j), Eigen::Vector3d::Zero()).z();
    m.col(j) = to_cage(j, pair_field_T(g.shape, g.size_m(j), g.spacing_m(j), to_local(j, p)) / centre);
  }
  return m;
}

Eigen::Matrix3d coil_matrix_at(const Eigen::Matrix3d& c, const CoilPairLayout& g, const Eigen::Vector3d& p) {
  const Eigen::Matrix3d rel = relative_coil_field(g, p);
  Eigen::Matrix3d out;
  for (int j = 0; j < 3; ++j) {
    const Eigen::Vector3d col = c.col(j);
    const Eigen::Matrix3d turn = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::Unit(j), col).toRotationMatrix();
    out.col(j) = col.norm() * (turn * rel.col(j));
  }
  return out;
}

}  // namespace hh::cage::sim
