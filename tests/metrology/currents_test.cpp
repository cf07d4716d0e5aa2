// SPDX-License-Identifier: MIT
#include "metrology/currents.hpp"

#include <cmath>

#include <catch2/catch.hpp>

using namespace hh::metrology;

TEST_CASE("the read-back is used on the axes where it resolves finer than the set point") {
  std::array<SupplyAxis, 3> axes;
  axes[0] = {.setpoint_step_A = 1e-3,
             .readback_step_A = 1e-4,
             .has_readback = true,
             .setpoint_gain_sigma = 1e-3,
             .setpoint_offset_sigma_A = 2e-3,
             .readback_gain_sigma = 5e-4,
             .readback_offset_sigma_A = 1e-3};
  axes[1] = {.setpoint_step_A = 1e-3,
             .readback_step_A = 1e-3,
             .has_readback = true,
             .setpoint_gain_sigma = 1e-3,
             .setpoint_offset_sigma_A = 2e-3};
  axes[2] = {.setpoint_step_A = 1e-3, .readback_step_A = 1e-5, .has_readback = false};
  const CurrentChoice c = choose_currents(axes);
  CHECK(c.use_readback[0]);
  CHECK_FALSE(c.use_readback[1]);  // equal steps: no gain
  CHECK_FALSE(c.use_readback[2]);  // none stored
  CHECK(c.resolution_sigma_A[0] == Approx(1e-4 / std::sqrt(12.0)));
  CHECK(c.resolution_sigma_A[1] == Approx(1e-3 / std::sqrt(12.0)));
  CHECK(c.gain_sigma[0] == Approx(5e-4));
  CHECK(c.offset_sigma_A[0] == Approx(1e-3));
  CHECK(c.gain_sigma[1] == Approx(1e-3));
  CHECK(c.offset_sigma_A[1] == Approx(2e-3));
  CHECK_THAT(c.explanation, Catch::Contains("x: read-back current") && Catch::Contains("no read-back"));

  Samples set(3, 2), back(3, 2);
  set << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  back << 0.1001, 0.2002, 0.3003, 0.4004, 0.5005, 0.6006;
  const Samples chosen = select_currents(set, back, c);
  CHECK(chosen(0, 1) == 0.2002);
  CHECK(chosen(1, 0) == 0.3);
  CHECK(chosen(2, 1) == 0.6);
  back(0, 1) = std::nan("");
  CHECK_THROWS_WITH(select_currents(set, back, c), Catch::Contains("set point 1, axis x"));
}

TEST_CASE("an unknown set-point step counts as coarser, a ± bound is rectangular") {
  std::array<SupplyAxis, 3> axes;
  axes[0].has_readback = true;
  axes[0].readback_step_A = 1e-4;
  CHECK(choose_currents(axes).use_readback[0]);
  CHECK(sigma_of_bound(3e-3) == Approx(3e-3 / std::sqrt(3.0)));
  axes[1].setpoint_step_A = -1;
  CHECK_THROWS_WITH(choose_currents(axes), Catch::Contains("axis y") && Catch::Contains("setpoint_step_A"));
}
