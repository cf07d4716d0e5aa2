// SPDX-License-Identifier: MIT
#include "metrology/linearity.hpp"

#include <cmath>

#include <catch2/catch.hpp>

using namespace hh::metrology;

TEST_CASE("a scale error growing with the field gives its slope, a straight transfer has no deviation") {
  // measured = M·(1 + 100e-6 + 20e-6·M/10 µT): scale error 100 ppm + 20 ppm per 10 µT; a quadratic transfer.
  std::vector<MagnitudeStep> steps;
  for (double M : {10.0, 20.0, 40.0, 60.0, 80.0})
    for (int repeat = 0; repeat < 3; ++repeat) {
      const double commanded = M * (1 + 1e-7 * repeat);  // within the grouping tolerance of M
      steps.push_back({commanded, commanded * (1 + 100e-6 + 2e-6 * M), 0.002});
    }
  const Linearity l = linearity(steps);
  REQUIRE(l.magnitudes_uT.size() == 5);
  CHECK(l.magnitudes_uT[0] == Approx(10.0));
  CHECK(l.scale_error_ppm[0] == Approx(120.0).margin(0.1));
  CHECK(l.scale_error_ppm[4] == Approx(260.0).margin(0.1));
  CHECK(l.slope_ppm_per_10uT == Approx(20.0).margin(0.01));
  CHECK(l.slope_sigma_ppm_per_10uT > 0);
  // The quadratic term 2e-6·M² deviates from its best straight line by a few nT.
  CHECK(l.max_deviation_nT > 1.0);
  CHECK(l.max_deviation_nT < 5.0);

  std::vector<MagnitudeStep> straight;
  for (double M : {10.0, 30.0, 50.0}) straight.push_back({M, 0.05 + M * (1 + 300e-6), 0.001});
  CHECK(linearity(straight).max_deviation_nT == Approx(0.0).margin(1e-6));
}

TEST_CASE("magnitude steps from per-axis values, and bad steps refused") {
  Samples cmd(3, 2), cal(3, 2), sig(3, 2);
  cmd << 10, 0, 0, 20, 0, 0;
  cal << 10.001, 0, 0, 20.004, 0, 0;
  sig << 0.002, 0.1, 0.1, 0.003, 0.1, 0.1;  // column 0 along x, column 1 along y
  const auto steps = magnitude_steps(cmd, cal, sig);
  CHECK(steps[0].measured_uT == Approx(10.001));
  CHECK(steps[0].sigma_uT == Approx(0.002));
  CHECK(steps[1].sigma_uT == Approx(0.003));
  CHECK_THROWS_WITH(linearity({{50, 50, 0.01}, {50, 50, 0.01}}), Catch::Contains("two distinct"));
  CHECK_THROWS_WITH(linearity({{50, 50, 0}, {10, 10, 0.01}}), Catch::Contains("step 0 has sigma"));
  CHECK_THROWS_AS(magnitude_steps(cmd, Samples(3, 1), sig), std::invalid_argument);
}
