// SPDX-License-Identifier: MIT
#include "analysis/dwell_thirds.hpp"

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/QR>

#include "calib/noise_model.hpp"

namespace hh::analysis {

Eigen::Vector3d DwellThirds::sigma() const {
  return dof > 0 ? Eigen::Vector3d((ss / dof).cwiseSqrt()) : Eigen::Vector3d::Zero();
}

std::optional<DwellThirds> dwell_thirds(const std::vector<Eigen::Vector3d>& v, const std::vector<double>& t,
                                        double mains_hz) {
  const auto n = static_cast<Eigen::Index>(v.size());
  if (n < 6) return std::nullopt;
  const Eigen::Index n3 = n / 3;
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(n, 7);
  X.col(0).head(n3).setOnes();
  X.col(1).segment(n3, n - 2 * n3).setOnes();
  X.col(2).tail(n3).setOnes();
  Eigen::Index columns = 3;
  if (mains_hz > 0 && std::ssize(t) == n && n > 7) {
    X.rightCols(4) = calib::mains_columns(Eigen::Map<const Eigen::VectorXd>(t.data(), n), mains_hz);
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(X);
    qr.setThreshold(1e-6);
    if (qr.rank() == 7) columns = 7;
  }
  const Eigen::MatrixXd A = X.leftCols(columns);
  const Eigen::LDLT<Eigen::MatrixXd> normal(A.transpose() * A);
  DwellThirds out;
  out.mains_removed = columns == 7;
  out.factor = normal.solve(Eigen::MatrixXd::Identity(columns, columns)).topLeftCorner(3, 3);
  out.dof = static_cast<int>(n - columns);
  for (int a = 0; a < 3; ++a) {
    Eigen::VectorXd y(n);
    for (Eigen::Index k = 0; k < n; ++k) y(k) = v[std::size_t(k)](a);
    const Eigen::VectorXd beta = normal.solve(A.transpose() * y);
    out.level.row(a) = beta.head(3).transpose();
    out.ss(a) = (y - A * beta).squaredNorm();
  }
  if (!out.factor.allFinite() || out.difference_factor() <= 0) return std::nullopt;
  return out;
}

}  // namespace hh::analysis
