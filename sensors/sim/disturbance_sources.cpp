// SPDX-License-Identifier: MIT
#include "sensors/sim/disturbance_sources.hpp"

#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

#include "common/eigen_toml.hpp"
#include "common/errors.hpp"

namespace hh::sensors::sim {
namespace {

constexpr double kMu0Over4PiUt = 0.1;  // µ0/4π = 1e-7 T·m/A, in µT·m/A
constexpr int kLoopSegments = 360;

Eigen::Vector3d dipole_uT(const Eigen::Vector3d& moment_Am2, const Eigen::Vector3d& u_m) {
  const double r = u_m.norm();
  const Eigen::Vector3d h = u_m / r;
  return kMu0Over4PiUt * (3.0 * h * h.dot(moment_Am2) - moment_Am2) / (r * r * r);
}

// Biot–Savart of N turns carrying i over a regular polygon of kLoopSegments sides inscribed in the circle.
Eigen::Vector3d loop_uT(const DisturbanceSource& loop, const Eigen::Vector3d& point_m, double current_A) {
  const Eigen::Vector3d n = loop.axis.normalized();
  const Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  Eigen::Vector3d B = Eigen::Vector3d::Zero();
  auto vertex = [&](int k) {
    const double phi = 2 * std::numbers::pi * k / kLoopSegments;
    return Eigen::Vector3d(loop.position_m + loop.radius_m * (std::cos(phi) * e1 + std::sin(phi) * e2));
  };
  Eigen::Vector3d a = vertex(0);
  for (int k = 1; k <= kLoopSegments; ++k) {
    const Eigen::Vector3d b = vertex(k);
    // The finite straight segment a→b: B = (μ0 I/4π)·(r1×r2)(|r1|+|r2|)/(|r1||r2|(|r1||r2| + r1·r2)).
    const Eigen::Vector3d r1 = a - point_m, r2 = b - point_m;
    const double n1 = r1.norm(), n2 = r2.norm();
    const double denom = n1 * n2 * (n1 * n2 + r1.dot(r2));
    if (denom > 0) B += r1.cross(r2) * (n1 + n2) / denom;
    a = b;
  }
  return kMu0Over4PiUt * loop.turns * current_A * B;
}

}  // namespace

double rod_moment_per_A(const DisturbanceSource& rod) {
  return rod.turns * rod.core_area_m2 * rod.effective_permeability;
}

double rod_moment_Am2(const DisturbanceSource& rod, double current_A, double state) {
  const double linear = rod_moment_per_A(rod) * current_A;
  const double m = rod.saturation_moment_Am2 > 0
                       ? rod.saturation_moment_Am2 * std::tanh(linear / rod.saturation_moment_Am2)
                       : linear;
  return m + rod.remanence_moment_Am2 * state;
}

Eigen::Vector3d source_field_uT(const DisturbanceSource& source, const Eigen::Vector3d& point_m, double current_A,
                                double state) {
  if (source.kind == DisturbanceKind::current_loop) return loop_uT(source, point_m, current_A);
  return dipole_uT(rod_moment_Am2(source, current_A, state) * source.axis.normalized(), point_m - source.position_m);
}

Eigen::Vector3d source_field_per_A_uT(const DisturbanceSource& source, const Eigen::Vector3d& point_m) {
  if (source.kind == DisturbanceKind::current_loop) return loop_uT(source, point_m, 1.0);
  return dipole_uT(rod_moment_per_A(source) * source.axis.normalized(), point_m - source.position_m);
}

Eigen::Vector3d source_remanence_uT(const DisturbanceSource& source, const Eigen::Vector3d& point_m) {
  if (source.kind == DisturbanceKind::current_loop) return Eigen::Vector3d::Zero();
  return dipole_uT(source.remanence_moment_Am2 * source.axis.normalized(), point_m - source.position_m);
}

void DisturbanceChannelState::set(double current_A) {
  current_A_ = current_A;
  if (!off()) last_ = current_A > 0 ? 1.0 : -1.0;
}

DisturbanceBoard::DisturbanceBoard(std::vector<DisturbanceSource> sources) : shared_(std::make_shared<Shared>()) {
  shared_->states.assign(sources.size(), DisturbanceChannelState());
  shared_->sources = std::move(sources);
}

DisturbanceBoard::FieldAtPosition DisturbanceBoard::wrap(FieldAtPosition cage_field_at) const {
  return [cage_field_at = std::move(cage_field_at), board = *this](const Eigen::Vector3d& position_m) -> FieldSource {
    FieldSource cage = cage_field_at(position_m);
    return [cage, board, position_m](double t_s) { return Eigen::Vector3d(cage(t_s) + board.field_uT(position_m)); };
  };
}

Eigen::Vector3d DisturbanceBoard::field_uT(const Eigen::Vector3d& position_m) const {
  const std::lock_guard lock(shared_->mutex);
  Eigen::Vector3d B = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < shared_->sources.size(); ++k)
    B += source_field_uT(shared_->sources[k], position_m, shared_->states[k].current_A(), shared_->states[k].state());
  return B;
}

void DisturbanceBoard::set_current(const std::string& channel, double current_A) {
  const std::lock_guard lock(shared_->mutex);
  bool found = false;
  for (std::size_t k = 0; k < shared_->sources.size(); ++k)
    if (shared_->sources[k].channel == channel) {
      shared_->states[k].set(current_A);
      found = true;
    }
  if (!found) throw InputError("the simulated satellite has no disturbance channel '" + channel + "'");
}

std::vector<DisturbanceSource> parse_disturbance_sections(const TomlSection& disturbance) {
  std::vector<DisturbanceSource> out;
  for (const std::string& channel : disturbance.keys()) {
    const TomlSection s = disturbance.section(channel);
    DisturbanceSource d;
    d.channel = channel;
    d.kind = s.choice("kind", {"torquer_rod", "current_loop"}) == "torquer_rod" ? DisturbanceKind::torquer_rod
                                                                                : DisturbanceKind::current_loop;
    d.position_m = vector3_at(s, "position_m");
    if (d.position_m.cwiseAbs().maxCoeff() > 5) s.fail("position_m", "must be within ±5 m of the cage centre");
    d.axis = vector3_at(s, "axis");
    if (!(d.axis.norm() > 1e-9)) s.fail("axis", "must be a non-zero direction");
    d.turns = s.number_in("turns", 1e-6, 1e6);
    if (d.kind == DisturbanceKind::torquer_rod) {
      d.core_area_m2 = s.number_in("core_area_m2", 1e-9, 0.01);
      d.effective_permeability = s.number_in("effective_permeability", 1.0, 1e6);
      if (s.has("saturation_moment_Am2")) d.saturation_moment_Am2 = s.number_in("saturation_moment_Am2", 0.0, 1e4);
      if (s.has("remanence_moment_Am2")) d.remanence_moment_Am2 = s.number_in("remanence_moment_Am2", 0.0, 1e4);
    } else {
      d.radius_m = s.number_in("radius_m", 1e-4, 2.0);
    }
    s.reject_unknown();
    out.push_back(d);
  }
  return out;
}

}  // namespace hh::sensors::sim
