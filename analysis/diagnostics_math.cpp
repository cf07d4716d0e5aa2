// SPDX-License-Identifier: MIT
#include "analysis/diagnostics_math.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/QR>

#include "calib/chi_square.hpp"

namespace hh::analysis {

double chi_square_quantile_upper(double p, double dof) {
  if (!(p > 0 && p < 1) || !(dof > 0)) throw std::invalid_argument("chi_square_quantile_upper: p in (0, 1), dof > 0");
  double lo = 0, hi = dof + 10 * std::sqrt(2 * dof) + 50;
  while (calib::chi_square_upper_tail(hi, dof) > p) hi *= 2;
  for (int i = 0; i < 200 && hi - lo > 1e-9 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (calib::chi_square_upper_tail(mid, dof) > p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

Polynomial::Polynomial(const std::vector<double>& t, const std::vector<double>& y, int degree) {
  if (t.size() != y.size() || t.empty() || degree < 0)
    throw std::invalid_argument("Polynomial: as many times as values, at least one, degree >= 0");
  const auto [lo, hi] = std::minmax_element(t.begin(), t.end());
  t_lo_ = *lo;
  t_hi_ = *hi > *lo ? *hi : *lo + 1;
  degree = std::min<int>(degree, static_cast<int>(t.size()) - 1);
  Eigen::MatrixXd X(static_cast<Eigen::Index>(t.size()), degree + 1);
  Eigen::VectorXd Y(X.rows());
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    const double s = (2 * t[std::size_t(i)] - t_lo_ - t_hi_) / (t_hi_ - t_lo_);
    double power = 1;
    for (int k = 0; k <= degree; ++k, power *= s) X(i, k) = power;
    Y(i) = y[std::size_t(i)];
  }
  c_ = X.colPivHouseholderQr().solve(Y);
}

double Polynomial::operator()(double t) const {
  const double s = (2 * t - t_lo_ - t_hi_) / (t_hi_ - t_lo_);
  double value = 0, power = 1;
  for (Eigen::Index k = 0; k < c_.size(); ++k, power *= s) value += c_(k) * power;
  return value;
}

}  // namespace hh::analysis
