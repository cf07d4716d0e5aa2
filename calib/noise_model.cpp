// SPDX-License-Identifier: MIT
#include "calib/noise_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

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

FlickerEstimate flicker_level(const Eigen::VectorXd& t, const Eigen::VectorXd& r, const Eigen::MatrixXd& V,
                              double min_block_s) {
  FlickerEstimate out;
  const Eigen::Index n = t.size();
  if (n < 16 || r.size() != n || V.rows() != n || V.cols() != n || !(min_block_s > 0)) return out;
  const double first = t.minCoeff(), span = t.maxCoeff() - first;
  // One value per pair of neighbouring blocks: half the squared difference of their means less what V predicts.
  std::vector<double> x;
  for (double tau = min_block_s; tau <= span / 8; tau *= 2) {
    const auto blocks = static_cast<std::size_t>(std::floor(span / tau)) + 1;
    std::vector<std::vector<Eigen::Index>> members(blocks);
    for (Eigen::Index k = 0; k < n; ++k)
      members[std::min(blocks - 1, static_cast<std::size_t>(std::floor((t(k) - first) / tau)))].push_back(k);
    std::vector<double> here;
    for (std::size_t b = 0; b + 1 < blocks; ++b) {
      const auto& a = members[b];
      const auto& c = members[b + 1];
      if (a.empty() || c.empty()) continue;
      std::vector<std::pair<Eigen::Index, double>> d;  // the difference of the two means as weights
      for (Eigen::Index k : a) d.emplace_back(k, -1.0 / static_cast<double>(a.size()));
      for (Eigen::Index k : c) d.emplace_back(k, 1.0 / static_cast<double>(c.size()));
      double diff = 0, var = 0;
      for (const auto& [i, wi] : d) {
        diff += wi * r(i);
        for (const auto& [j, wj] : d) var += wi * wj * V(i, j);
      }
      here.push_back(0.5 * (diff * diff - var));
    }
    if (here.size() < 4) break;
    x.insert(x.end(), here.begin(), here.end());
    ++out.octaves;
  }
  if (x.size() < 8) return out;
  const double N = static_cast<double>(x.size());
  double mean = 0, ss = 0;
  for (double v : x) mean += v / N;
  for (double v : x) ss += (v - mean) * (v - mean);
  out.excess_se_uT2 = std::sqrt(ss / (N * (N - 1)));
  out.excess_uT2 = mean;
  // Only an excess that stands out of its own scatter (2 standard errors): noise of the estimate is no level.
  if (mean > 2 * out.excess_se_uT2) out.level_uT2 = mean / (2 * std::numbers::ln2);
  return out;
}

Eigen::MatrixXd flicker_covariance(const Eigen::VectorXd& t, double level, double low_hz, double high_hz) {
  const Eigen::Index n = t.size();
  Eigen::MatrixXd V = Eigen::MatrixXd::Zero(n, n);
  if (!(level > 0) || !(low_hz > 0) || !(high_hz > low_hz)) return V;
  // Corners at the geometric middle of each decade-wide band, so that the sum's spectrum follows h/f across it.
  const double width = std::log10(high_hz / low_hz);
  const int decades = std::max(1, static_cast<int>(std::ceil(width - 1e-9)));
  const double step = width / decades;
  const double variance = level * std::log(high_hz / low_hz) / decades;
  for (int k = 0; k < decades; ++k) {
    const double corner_hz = low_hz * std::pow(10.0, step * (k + 0.5));
    const double tau_s = 1.0 / (2 * std::numbers::pi * corner_hz);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j) V(i, j) += variance * std::exp(-std::abs(t(i) - t(j)) / tau_s);
  }
  return V;
}

CommonDriftEstimate common_drift_level(const std::vector<int>& rank, const std::vector<int>& instrument,
                                       const std::vector<Eigen::Vector3d>& gain, const Eigen::VectorXd& r, int lags) {
  CommonDriftEstimate out;
  const std::size_t n = rank.size();
  if (n == 0 || instrument.size() != n || gain.size() != n || static_cast<std::size_t>(r.size()) != n) return out;
  const int ranks = *std::max_element(rank.begin(), rank.end()) + 1;
  std::vector<std::vector<std::size_t>> at(static_cast<std::size_t>(std::max(0, ranks)));
  for (std::size_t i = 0; i < n; ++i)
    if (rank[i] >= 0) at[std::size_t(rank[i])].push_back(i);
  // Products of different instruments' residuals one set point apart (lag 0 or 1), against gain·gain.
  auto each_pair = [&](std::size_t k, int lag, auto&& use) {
    if (k + std::size_t(lag) >= at.size()) return;
    for (std::size_t i : at[k])
      for (std::size_t j : at[k + std::size_t(lag)]) {
        if (instrument[i] == instrument[j] || (lag == 0 && j <= i)) continue;
        use(gain[i].dot(gain[j]), r(Eigen::Index(i)) * r(Eigen::Index(j)));
      }
  };
  double sxx0 = 0, sxy0 = 0, sxx1 = 0, sxy1 = 0, sxx2 = 0, sxy2 = 0;
  for (std::size_t k = 0; k < at.size(); ++k) {
    each_pair(k, 0, [&](double x, double y) {
      sxx0 += x * x;
      sxy0 += x * y;
      ++out.pairs;
    });
    each_pair(k, 1, [&](double x, double y) {
      sxx1 += x * x;
      sxy1 += x * y;
    });
    each_pair(k, 2, [&](double x, double y) {
      sxx2 += x * x;
      sxy2 += x * y;
    });
  }
  if (!(sxx0 > 0) || out.pairs < 16) return out;
  out.raw_uT2 = sxy0 / sxx0;
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(1, Eigen::Index(at.size()));
  for (std::size_t k = 0; k < at.size(); ++k)
    each_pair(k, 0, [&](double x, double y) { g(0, Eigen::Index(k)) += x * (y - out.raw_uT2 * x) / sxx0; });
  out.se_uT2 = std::sqrt(std::max(0.0, newey_west(g, lags)(0, 0)));
  if (!(out.raw_uT2 > 2 * out.se_uT2)) return out;
  const double c1 = sxx1 > 0 ? sxy1 / sxx1 : 0.0, c2 = sxx2 > 0 ? sxy2 / sxx2 : 0.0;
  if (c1 > 0) {
    // ρ no lower than the lag-1 ratio itself (all of it AR(1)), and an AR part only where it is more than a trace.
    const double rho = std::clamp(c2 > 0 ? c2 / c1 : 0.0, std::min(c1 / out.raw_uT2, 0.98), 0.98);
    if (rho >= 0.2) {
      out.correlation = rho;
      out.level_uT2 = std::min(out.raw_uT2, c1 / rho);
    }
  }
  out.per_dwell_uT2 = out.raw_uT2 - out.level_uT2;
  return out;
}

double common_drift_at(double level, double rho, double per_dwell, int gap) {
  return level * std::pow(rho, gap) + (gap == 0 ? per_dwell : 0.0);
}

Eigen::MatrixXd common_drift_covariance(const std::vector<int>& rank, const std::vector<Eigen::Vector3d>& gain,
                                        double level, double rho, double per_dwell) {
  const auto n = static_cast<Eigen::Index>(rank.size());
  Eigen::MatrixXd V(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j)
      V(i, j) = common_drift_at(level, rho, per_dwell, std::abs(rank[std::size_t(i)] - rank[std::size_t(j)])) *
                gain[std::size_t(i)].dot(gain[std::size_t(j)]);
  return V;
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
