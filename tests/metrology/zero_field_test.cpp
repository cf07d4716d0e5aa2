// SPDX-License-Identifier: MIT
#include "metrology/zero_field.hpp"

#include <cmath>

#include <Eigen/LU>
#include <catch2/catch.hpp>

using namespace hh::metrology;

TEST_CASE("zero-field offset: the calibrated null reading minus the commanded null field") {
  FitParams cal;
  cal.Kc = Eigen::Vector3d(2.0, 1.0, 1.0).asDiagonal();
  cal.bc = {-1.0, 0.5, 0.0};
  Samples raw(3, 4), sig = Samples::Constant(3, 4, 0.004), cmd = Samples::Zero(3, 4);
  // True offset error of the calibration at zero: (+3, −2, +1) nT.
  for (int i = 0; i < 4; ++i) raw.col(i) = cal.Kc.inverse() * (Eigen::Vector3d(3e-3, -2e-3, 1e-3) - cal.bc);
  Matrix12d cov = Matrix12d::Zero();
  cov(bc_index(1), bc_index(1)) = 0.003 * 0.003;
  const ZeroField z = zero_field_offset(raw, sig, cmd, cal, cov);
  CHECK(z.offset_nT[0] == Approx(3.0).epsilon(1e-6));
  CHECK(z.offset_nT[1] == Approx(-2.0).epsilon(1e-6));
  CHECK(z.steps == 4);
  // σ: the mean of 4 readings (4 nT each → 2 nT) through Kc, and bc's σ on y.
  CHECK(z.sigma_nT[0] == Approx(4.0));
  CHECK(z.sigma_nT[1] == Approx(std::sqrt(2.0 * 2.0 + 3.0 * 3.0)));
  CHECK_THROWS_WITH(zero_field_offset(Samples(3, 0), Samples(3, 0), Samples(3, 0), cal, cov),
                    Catch::Contains("no null steps"));
  CHECK_THROWS_AS(zero_field_offset(raw, Samples(3, 2), cmd, cal, cov), std::invalid_argument);
}
