// SPDX-License-Identifier: MIT
#include "calib/robust_scale.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace hh::calib {

double median_in_place(Eigen::VectorXd& values) {
  if (values.size() == 0) return 0.0;
  double* begin = values.data();
  double* end = begin + values.size();
  double* mid = begin + values.size() / 2;
  std::nth_element(begin, mid, end);
  if (values.size() % 2 == 1) return *mid;
  return 0.5 * (*std::max_element(begin, mid) + *mid);
}

double median(const Eigen::VectorXd& values) {
  Eigen::VectorXd copy = values;
  return median_in_place(copy);
}

double mad_sigma(const Eigen::VectorXd& residuals) {
  const double m = median(residuals);
  Eigen::VectorXd deviations = (residuals.array() - m).abs().matrix();
  return 1.4826 * median_in_place(deviations);
}

double outlier_threshold(std::size_t n) {
  // Solve erfc(t/√2) = rate/n by bisection: erfc is monotone and the answer lies in [0, 40].
  const double target = kFalseFlagRate / static_cast<double>(std::max<std::size_t>(n, 1));
  double lo = 0, hi = 40;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (std::erfc(mid / std::sqrt(2.0)) > target ? lo : hi) = mid;
  }
  return std::max(kOutlierSigmas, hi);
}

}  // namespace hh::calib
