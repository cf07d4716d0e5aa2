// SPDX-License-Identifier: MIT
#include "metrology/axis_sweeps.hpp"

#include <cmath>
#include <numbers>

#include <catch2/catch.hpp>

using namespace hh::metrology;

TEST_CASE("axis sweeps: scale error per axis and the non-orthogonality of the calibrated axes") {
  // A calibrated sensor that reads x 200 ppm high and whose y axis leans 30 arcsec towards x.
  const double lean = 30.0 / 3600 * std::numbers::pi / 180;
  Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
  M(0, 0) = 1 + 200e-6;
  M(0, 1) = std::sin(lean);
  M(1, 1) = std::cos(lean);
  const Eigen::Vector3d offset(0.01, -0.02, 0.03);
  std::array<AxisSweep, 3> sweeps;
  for (int a = 0; a < 3; ++a) {
    Samples cmd = Samples::Zero(3, 5);
    for (int i = 0; i < 5; ++i) cmd(a, i) = -40 + 20 * i;
    sweeps[static_cast<std::size_t>(a)] = {cmd, (M * cmd).colwise() + offset};
  }
  const AxisSweepScores s = axis_sweep_scores(sweeps);
  CHECK(s.scale_error_ppm[0] == Approx(200).margin(1e-3));
  CHECK(s.scale_error_ppm[1] == Approx(0).margin(1e-3));
  CHECK(s.scale_error_ppm[2] == Approx(0).margin(1e-3));
  CHECK(s.orthogonality_arcsec[0] == Approx(-30).margin(0.01));  // x and y closer than 90°
  CHECK(s.orthogonality_arcsec[1] == Approx(0).margin(1e-6));
  CHECK(s.orthogonality_arcsec[2] == Approx(0).margin(1e-6));

  sweeps[2].commanded_uT.row(2).setConstant(5);
  CHECK_THROWS_WITH(axis_sweep_scores(sweeps), Catch::Contains("axis sweep z"));
}
