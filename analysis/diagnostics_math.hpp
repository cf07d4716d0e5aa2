// SPDX-License-Identifier: MIT
#pragma once
// Small statistics shared by the diagnostics: the χ² quantile, a weighted straight line, the median.
#include <vector>

#include <Eigen/Core>

namespace hh::analysis {

// x with P(χ²_dof > x) = p (0 < p < 1), by bisection on calib's upper tail.
[[nodiscard]] double chi_square_quantile_upper(double p, double dof);

[[nodiscard]] double median(std::vector<double> v);

// Least-squares polynomial of `degree` in t scaled to [−1, 1] over [t_lo, t_hi].
class Polynomial {
 public:
  Polynomial(const std::vector<double>& t, const std::vector<double>& y, int degree);
  [[nodiscard]] double operator()(double t) const;

 private:
  double t_lo_ = 0, t_hi_ = 1;
  Eigen::VectorXd c_;
};

}  // namespace hh::analysis
