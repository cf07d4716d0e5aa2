// SPDX-License-Identifier: MIT
#include "analysis/drift.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/QR>

#include "calib/chi_square.hpp"

namespace hh::analysis {

std::optional<double> drift_significance(const std::map<int, std::vector<Eigen::Vector3d>>& checks) {
  if (checks.size() < 2) return std::nullopt;
  double within = 0, within_dof = 0;
  Eigen::Vector3d grand = Eigen::Vector3d::Zero();
  std::vector<std::pair<Eigen::Vector3d, double>> means;
  double total = 0;
  for (const auto& [index, raws] : checks) {
    if (raws.size() < 2) return std::nullopt;
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (const auto& r : raws) m += r / static_cast<double>(raws.size());
    for (const auto& r : raws) within += (r - m).squaredNorm();
    within_dof += 3.0 * static_cast<double>(raws.size() - 1);
    means.emplace_back(m, static_cast<double>(raws.size()));
    grand += m * static_cast<double>(raws.size());
    total += static_cast<double>(raws.size());
  }
  grand /= total;
  const double sigma2 = within / within_dof;
  if (!(sigma2 > 0)) return std::nullopt;
  double chi2 = 0;
  for (const auto& [m, n] : means) chi2 += (m - grand).squaredNorm() * n / sigma2;
  return calib::chi_square_upper_tail(chi2, 3.0 * static_cast<double>(means.size() - 1));
}

DriftModel::DriftModel(std::vector<std::pair<double, Eigen::Vector3d>> checks) {
  if (checks.size() < 3) return;
  std::sort(checks.begin(), checks.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  t_lo_ = checks.front().first;
  t_hi_ = checks.back().first;
  if (!(t_hi_ > t_lo_)) return;
  degree_ = checks.size() >= 4 ? 2 : 1;
  Eigen::MatrixXd A(static_cast<Eigen::Index>(checks.size()), degree_ + 1);
  Eigen::MatrixXd y(static_cast<Eigen::Index>(checks.size()), 3);
  for (std::size_t k = 0; k < checks.size(); ++k) {
    const double tau = scaled(checks[k].first);
    for (int d = 0; d <= degree_; ++d) A(static_cast<Eigen::Index>(k), d) = std::pow(tau, d);
    y.row(static_cast<Eigen::Index>(k)) = checks[k].second.transpose();
  }
  coefficients_ = A.colPivHouseholderQr().solve(y);
}

Eigen::Vector3d DriftModel::at(double t_s) const {
  if (!active()) return Eigen::Vector3d::Zero();
  const double tau = scaled(std::clamp(t_s, t_lo_, t_hi_));
  Eigen::RowVectorXd basis(degree_ + 1);
  for (int d = 0; d <= degree_; ++d) basis[d] = std::pow(tau, d);
  return (basis * coefficients_).transpose() - reference_;
}

DriftSummary summarise_drift(const std::vector<std::pair<double, Eigen::Vector3d>>& track) {
  DriftSummary s;
  if (track.empty()) return s;
  const Eigen::Vector3d first = track.front().second;
  double worst = 0;
  for (const auto& [t, h] : track) worst = std::max(worst, (h - first).norm());
  s.max_uT = worst;
  if (track.size() >= 2 && track.back().first > track.front().first) {
    // Least-squares slope per axis, in µT per hour.
    double tm = 0;
    for (const auto& e : track) tm += e.first / static_cast<double>(track.size());
    Eigen::Vector3d hm = Eigen::Vector3d::Zero(), num = Eigen::Vector3d::Zero();
    for (const auto& e : track) hm += e.second / static_cast<double>(track.size());
    double den = 0;
    for (const auto& e : track) {
      num += (e.first - tm) * (e.second - hm);
      den += (e.first - tm) * (e.first - tm);
    }
    s.rate_uT_per_h = num / den * 3600.0;
  }
  return s;
}

}  // namespace hh::analysis
