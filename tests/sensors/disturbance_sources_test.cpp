// SPDX-License-Identifier: MIT
#include "sensors/sim/disturbance_sources.hpp"

#include <cmath>
#include <numbers>

#include <Eigen/Geometry>
#include <catch2/catch.hpp>

using namespace hh::sensors::sim;

namespace {

DisturbanceSource rod() {
  DisturbanceSource s;
  s.kind = DisturbanceKind::torquer_rod;
  s.position_m = Eigen::Vector3d(0.01, 0.02, -0.03);
  s.axis = Eigen::Vector3d(0, 0, 2);  // normalised on use
  s.turns = 500;
  s.core_area_m2 = 7.85e-5;  // a 10 mm core
  s.effective_permeability = 50;
  return s;
}

}  // namespace

TEST_CASE("torquer rod: N·i·A·μ_eff in the linear range, tanh saturation, remanence while off",
          "[sensors][sim][disturbance]") {
  DisturbanceSource r = rod();
  CHECK(rod_moment_per_A(r) == Approx(500 * 7.85e-5 * 50));
  CHECK(rod_moment_Am2(r, 0.1, 0) == Approx(0.19625));
  r.saturation_moment_Am2 = 1.0;
  CHECK(rod_moment_Am2(r, 0.1, 0) == Approx(std::tanh(0.19625)));
  CHECK(rod_moment_Am2(r, 100.0, 0) == Approx(1.0));
  r.remanence_moment_Am2 = 0.004;
  CHECK(rod_moment_Am2(r, 0.0, -1) == Approx(-0.004));
  // The field on its axis 10 cm away: 2·1e-7·m/r³ T.
  r.saturation_moment_Am2 = r.remanence_moment_Am2 = 0;
  const Eigen::Vector3d on_axis = r.position_m + Eigen::Vector3d(0, 0, 0.1);
  CHECK(source_field_uT(r, on_axis, 0.1, 0).z() == Approx(0.1 * 2 * 0.19625 / 1e-3));
  CHECK(source_field_per_A_uT(r, on_axis).z() == Approx(10 * source_field_uT(r, on_axis, 0.1, 0).z()));
}

TEST_CASE("current loop: Biot–Savart on the axis and the far field of its dipole N·i·πa²",
          "[sensors][sim][disturbance]") {
  DisturbanceSource loop;
  loop.kind = DisturbanceKind::current_loop;
  loop.position_m = Eigen::Vector3d(0.05, 0, 0);
  loop.axis = Eigen::Vector3d(1, 1, 0);
  loop.turns = 3;
  loop.radius_m = 0.02;
  const Eigen::Vector3d n = loop.axis.normalized();
  // On the axis: μ0·N·I·a²/(2(a² + z²)^{3/2}).
  for (const double z : {0.0, 0.01, 0.05}) {
    const double expect_uT =
        4e-7 * std::numbers::pi * 3 * 0.5 * 0.02 * 0.02 / (2 * std::pow(0.02 * 0.02 + z * z, 1.5)) * 1e6;
    const Eigen::Vector3d B = source_field_uT(loop, loop.position_m + z * n, 0.5, 0);
    CHECK(B.dot(n) == Approx(expect_uT).epsilon(1e-4));
    CHECK((B - B.dot(n) * n).norm() < 1e-9 * expect_uT + 1e-12);
  }
  // 1 m away, off the axis, the dipole of moment N·i·πa² to (a/r)²: 4e-4.
  const Eigen::Vector3d u(0.3, -0.6, 0.74);
  const Eigen::Vector3d m = 3 * 0.5 * std::numbers::pi * 0.02 * 0.02 * n;
  const double r = u.norm();
  const Eigen::Vector3d dipole = 0.1 * (3 * u / r * (u / r).dot(m) - m) / (r * r * r);
  CHECK((source_field_uT(loop, loop.position_m + u, 0.5, 0) - dipole).norm() < 1e-3 * dipole.norm());
  CHECK(source_remanence_uT(loop, u).norm() == 0);
}

TEST_CASE("channel state: the sign of the last current that was on, while off", "[sensors][sim][disturbance]") {
  DisturbanceChannelState s(0.001);
  CHECK(s.state() == 0);
  s.set(0.2);
  CHECK(s.state() == 0);
  s.set(0.0005);
  CHECK(s.state() == 1);
  s.set(-0.1);
  s.set(0);
  CHECK(s.state() == -1);
  CHECK(s.off());
}
