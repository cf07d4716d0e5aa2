// SPDX-License-Identifier: MIT
#include "calib/noise_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/QR>

namespace hh::calib {

Eigen::MatrixXd mains_columns(const Eigen::VectorXd& t, double mains_hz) {
  Eigen::MatrixXd X(t.size(), 4);
  const double t0 = t.size() ? t.mean() : 0.0;
  for (int h = 1; h <= 2; ++h) {
    const double w = 2 * std::numbers::pi * mains_hz * h;
    for (Eigen::Index k = 0; k < t.size(); ++k) {
      X(k, 2 * h - 2) = std::sin(w * (t(k) - t0));
      X(k, 2 * h - 1) = std::cos(w * (t(k) - t0));
    }
  }
  return X;
}

DwellScatter dwell_scatter(const Eigen::VectorXd& t, const Eigen::Matrix3Xd& values, double mains_hz) {
  DwellScatter out;
  const Eigen::Index n = t.size();
  if (n < 2 || values.cols() != n) return out;
  int columns = 1;
  Eigen::MatrixXd X(n, 5);
  X.col(0).setOnes();
  if (mains_hz > 0 && n >= 4) {
    X.rightCols(4) = mains_columns(t, mains_hz);
    columns = 5;
  }
  Eigen::MatrixXd A = X.leftCols(columns);
  // Columns the instants cannot tell from the mean (samples at one mains phase) carry nothing: a rank-revealing QR
  // keeps only what the instants resolve, and the degrees of freedom count what was removed.
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  qr.setThreshold(1e-6);
  Eigen::Index rank = qr.rank();
  while (n - rank < 1 && columns > 1) {  // too few samples for the harmonics: about the mean only
    columns = 1;
    A = X.leftCols(1);
    qr.compute(A);
    rank = qr.rank();
  }
  if (n - rank < 1) return out;
  for (int a = 0; a < 3; ++a) {
    const Eigen::VectorXd y = values.row(a).transpose();
    const Eigen::VectorXd r = y - A * qr.solve(y);
    out.ss_uT2(a) = r.squaredNorm();
  }
  out.dof = static_cast<int>(n - rank);
  return out;
}

const char* to_string(NoiseComponent c) {
  switch (c) {
    case NoiseComponent::per_dwell:
      return "per_dwell";
    case NoiseComponent::drift:
      return "drift";
    case NoiseComponent::white:
      break;
  }
  return "white";
}

NoiseComponent NoiseComponents::dominant_component() const {
  const double w = white_mean_uT * white_mean_uT, d = per_dwell_uT * per_dwell_uT, s = drift_uT * drift_uT;
  if (d >= w && d >= s) return NoiseComponent::per_dwell;
  if (s >= w && s >= d) return NoiseComponent::drift;
  return NoiseComponent::white;
}

double excess_variance(const Eigen::VectorXd& r, const Eigen::VectorXd& v_white, const Eigen::VectorXd& h) {
  double num = 0, den = 0;
  for (Eigen::Index i = 0; i < r.size(); ++i) {
    const double keep = std::max(0.0, 1.0 - h(i));
    num += r(i) * r(i) - keep * v_white(i);
    den += keep;
  }
  return den > 0 ? std::max(0.0, num / den) : 0.0;
}

Eigen::MatrixXd newey_west(const Eigen::MatrixXd& g, int lags) {
  const Eigen::Index m = g.cols();
  // h_t = Σ_l w_l·g_(t+l): the Bartlett-weighted neighbourhood of each score, then S = Σ_t g_t·h_tᵀ.
  Eigen::MatrixXd h = g;
  for (int l = 1; l <= lags && l < m; ++l) {
    const double w = 1.0 - static_cast<double>(l) / (lags + 1);
    h.leftCols(m - l) += w * g.rightCols(m - l);
    h.rightCols(m - l) += w * g.leftCols(m - l);
  }
  const Eigen::MatrixXd s = g * h.transpose();
  return 0.5 * (s + s.transpose());
}

}  // namespace hh::calib
