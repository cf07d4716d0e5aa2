// SPDX-License-Identifier: MIT
#include "metrology/symmetric_gauge.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

namespace hh::metrology {

FitParams symmetric_gauge(const FitParams& scored) {
  const Eigen::Matrix3d& A = scored.Kc;
  if (!(std::abs(A.determinant()) > 0)) throw std::invalid_argument("symmetric_gauge: singular Kc");
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(A.transpose() * A);
  const Eigen::Matrix3d root =
      eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() * eig.eigenvectors().transpose();
  return {root, root * A.inverse() * scored.bc};
}

Matrix12d symmetric_gauge_covariance(const FitParams& scored, const Matrix12d& covariance) {
  const Vector12d x = pack(scored);
  Matrix12d J;
  for (int i = 0; i < 12; ++i) {
    const double h = 1e-7 * std::max(1.0, std::abs(x(i)));
    Vector12d up = x, down = x;
    up(i) += h;
    down(i) -= h;
    J.col(i) = (pack(symmetric_gauge(unpack(up))) - pack(symmetric_gauge(unpack(down)))) / (2 * h);
  }
  return J * covariance * J.transpose();
}

}  // namespace hh::metrology
