// SPDX-License-Identifier: MIT
// Field -> currents: exact solutions and every limit refused before anything is energised.
#include "cage/current_plan.hpp"

#include <cmath>

#include <Eigen/LU>
#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "common/errors.hpp"
#include "tests/cage/sim_fixture.hpp"

using namespace hh::cage;
using Catch::Matchers::Contains;

namespace {
// The example cage with a diagonal 50 µT/A matrix, ambient (10, 0, -20) µT and axis z unipolar.
CageConfig simple() {
  CageConfig c = test::example_config();
  c.coil_matrix_uT_per_A = 50 * Eigen::Matrix3d::Identity();
  c.given_ambient_uT = Eigen::Vector3d(10, 0, -20);
  c.axes[2].polarity = PolarityMethod::none;
  c.axes[2].relays.reset();
  c.axes[2].where_polarity = "cage.toml:40";
  return c;
}
}  // namespace

TEST_CASE("C·I = B - ambient, exactly", "[cage][plan]") {
  const CageConfig c = simple();
  const CurrentPlan p = plan_field(c, Eigen::Vector3d(60, -50, 30));
  CHECK(p.currents_A.isApprox(Eigen::Vector3d(1.0, -1.0, 1.0), 1e-15));
  CHECK(p.quantised_currents_A == Eigen::Vector3d(1.0, -1.0, 1.0));
  // Compliance: |I|·R + margin, rounded up to the 10 mV register step: 1 A × 3.3 Ω + 2 V = 5.30 V.
  CHECK(p.compliance_V(0) == Approx(5.30).epsilon(1e-12));
  CHECK(p.compliance_V(1) == Approx(5.20).epsilon(1e-12));
  CHECK(p.predicted_field_uT.isApprox(Eigen::Vector3d(60, -50, 30), 1e-15));

  // 0.0123456 A cannot be set on an RD6006 (1 mA steps): 0.012 A is, and the prediction says what that gives.
  const CurrentPlan q = plan_field(c, Eigen::Vector3d(10 + 50 * 0.0123456, 0, -20 + 50 * 0.5));
  CHECK(q.quantised_currents_A(0) == 0.012);
  CHECK(q.predicted_field_uT(0) == Approx(10 + 50 * 0.012).epsilon(1e-12));
  CHECK(quantise_current(*builtin_profile("riden-rd6012"), 1.234) == Approx(1.23));

  // The example's cross-coupled matrix: the solution reproduces B - ambient to rounding.
  const CageConfig e = test::example_config();
  const Eigen::Vector3d b(40, -70, 95);
  const CurrentPlan r = plan_field(e, b);
  CHECK((e.coil_matrix_uT_per_A * r.currents_A - (b - e.ambient_uT())).norm() < 1e-12);
}

TEST_CASE("every limit is refused with the axis and the current it would need", "[cage][plan]") {
  const CageConfig c = simple();
  const std::string max_current_where = c.limits.where.at("max_current_A");
  CHECK_THAT(max_current_where, Contains("sim.toml:"));
  // max_current_A: x needs (220 - 10) / 50 = 4.2 A.
  CageConfig big = c;
  big.limits.max_field_uT = 1000;
  CHECK_THROWS_WITH(
      plan_field(big, Eigen::Vector3d(220, 0, -20)),
      Contains("set point [220.000, 0.000, -20.000] µT: axis x needs +4.2000 A, beyond max_current_A = 4 A (" +
               max_current_where + ")"));
  CHECK_THROWS_AS(plan_field(big, Eigen::Vector3d(220, 0, -20)), hh::InputError);
  // A per-axis override applies to that axis only.
  big.axes[1].max_current_A = 1.5;
  big.axes[1].where_max_current = "cage.toml:31";
  CHECK_THROWS_WITH(plan_field(big, Eigen::Vector3d(10, -80, -20)),
                    Contains("axis y needs -1.6000 A, beyond max_current_A = 1.5 A (cage.toml:31)"));
  CHECK_NOTHROW(plan_field(big, Eigen::Vector3d(90, 0, -20)));  // x: 1.6 A is fine
  // max_voltage_V: 3 A × 3.3 Ω + 2 V = 11.9 V > 11 V.
  CageConfig low = c;
  low.axes[0].max_voltage_V = 11;
  low.limits.max_field_uT = 1000;
  CHECK_THROWS_WITH(
      plan_field(low, Eigen::Vector3d(160, 0, -20)),
      Contains("axis x needs +3.0000 A, i.e. 11.90 V of compliance") && Contains("beyond max_voltage_V = 11 V"));
  CHECK_NOTHROW(plan_field(low, Eigen::Vector3d(145, 0, -20)));  // 2.7 A: 10.91 V
  // max_field_uT bounds |B|: (120, 100, 0) has |B| = 156.205 µT.
  CHECK_THROWS_WITH(
      plan_field(c, Eigen::Vector3d(120, 100, 0)),
      Contains("|B| = 156.205 µT exceeds max_field_uT = 150 µT (" + c.limits.where.at("max_field_uT") + ")"));
  // Polarity "none": z can only drive positive current; -25 µT needs -0.1 A.
  CHECK_THROWS_WITH(plan_field(c, Eigen::Vector3d(10, 0, -25)),
                    Contains("axis z needs -0.1000 A, but its polarity is \"none\" (cage.toml:40)"));
  CHECK_NOTHROW(plan_field(c, Eigen::Vector3d(10, 0, -20)));  // zero current is fine
  // Currents given directly (characterisation) go through the same checks.
  CHECK_THROWS_WITH(plan_currents(c, Eigen::Vector3d(0, 4.5, 0)), Contains("axis y needs +4.5000 A"));
  CHECK_THROWS_WITH(plan_field(c, Eigen::Vector3d(std::nan(""), 0, 0)), Contains("not a finite field"));
}
