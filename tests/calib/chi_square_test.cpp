// SPDX-License-Identifier: MIT
#include "calib/chi_square.hpp"

#include <catch2/catch.hpp>

using hh::calib::gamma_q;

// Reference values: scipy.special.gammaincc 1.10.1 (Debian python3-scipy), printed with repr().
TEST_CASE("gamma_q matches SciPy's gammaincc across small and very large degrees of freedom", "[calib][chi2]") {
  struct Case {
    double a, x, q;
  };
  const Case cases[] = {
      {0.5, 0.1, 0.6547208460185768},    {3, 2.5, 0.5438131158833297},        {10, 20, 0.0049954123083075785},
      {500, 480, 0.8137180268096754},    {4995.5, 5100, 0.07036998272650416}, {499995.5, 500500, 0.23770465427988408},
      {1.5, 40, 3.0692774861724164e-17}, {2, 1e-3, 0.9999995003332084},
  };
  for (const auto& c : cases) {
    INFO("a = " << c.a << ", x = " << c.x);
    CHECK(gamma_q(c.a, c.x) == Approx(c.q).epsilon(1e-9));
  }
}

TEST_CASE("chi-square tail: limits and the median of chi2(2)", "[calib][chi2]") {
  CHECK(gamma_q(4, 0) == 1.0);
  // chi2 with 2 degrees of freedom is exponential: P(X >= x) = exp(-x/2).
  CHECK(hh::calib::chi_square_upper_tail(2 * std::log(2.0), 2) == Approx(0.5).epsilon(1e-14));
}
