// SPDX-License-Identifier: MIT
#pragma once
// First-order propagation of covariances through maps with no convenient closed-form derivative
// (normalisation, completion of squares, matrix inverse and polar decomposition).
#include <algorithm>
#include <cmath>

#include <Eigen/Core>

namespace hh::calib {

// Jacobian of f at x by central differences; the step for parameter k is rel·max(|x_k|, floor).
template <typename F, typename X>
[[nodiscard]] Eigen::MatrixXd central_jacobian(F f, const X& x, double rel, double floor) {
  const auto f0 = f(x);
  Eigen::MatrixXd J(f0.size(), x.size());
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    const double h = rel * std::max(std::abs(x[k]), floor);
    X plus = x, minus = x;
    plus[k] += h;
    minus[k] -= h;
    J.col(k) = (f(plus) - f(minus)) / (2 * h);
  }
  return J;
}

}  // namespace hh::calib
