// SPDX-License-Identifier: MIT
#pragma once
// Drift of the ambient field (or of a sensor's offset) during a run, as the ambient checks (coils off) see it.
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace hh::analysis {

// Below this χ² p the ambient checks are taken to disagree beyond their noise, and the drift is corrected.
inline constexpr double kDriftSignificance = 1e-3;

// Whether the ambient checks differ by more than their own noise: the check means against their grand mean,
// each with variance σ²/n (σ² pooled from the samples within the checks), as χ² with 3(K − 1) degrees of
// freedom. std::nullopt with fewer than two checks, a check of fewer than two samples, or no noise.
[[nodiscard]] std::optional<double> drift_significance(const std::map<int, std::vector<Eigen::Vector3d>>& checks);

// The drift as the sensor saw it at the ambient checks, as a smooth function of time: a least-squares
// polynomial of degree ≤ 2 per axis through the check means, held constant outside the checks. A smooth model
// averages the checks' own noise (σ/√n each) instead of passing it on, as interpolating check to check would.
class DriftModel {
 public:
  DriftModel() = default;
  // (check mid time s, mean reading µT) per check; inactive with fewer than three checks.
  explicit DriftModel(std::vector<std::pair<double, Eigen::Vector3d>> checks);
  [[nodiscard]] bool active() const { return degree_ > 0; }
  [[nodiscard]] int degree() const { return degree_; }
  // The drift at clock time t minus the reference.
  [[nodiscard]] Eigen::Vector3d at(double t_s) const;
  // Subtracted from every later at(): the mean drift over the fit samples, so that the fitted offset keeps the
  // ambient of the fit window.
  void set_reference(const Eigen::Vector3d& reference_uT) { reference_ += reference_uT; }

 private:
  [[nodiscard]] double scaled(double t) const { return (2 * t - t_lo_ - t_hi_) / (t_hi_ - t_lo_); }
  int degree_ = 0;
  double t_lo_ = 0, t_hi_ = 0;
  Eigen::MatrixXd coefficients_;
  Eigen::Vector3d reference_ = Eigen::Vector3d::Zero();
};

// The calibrated field at the checks (t_s, µT) → largest departure from the first check and the slope.
struct DriftSummary {
  std::optional<double> max_uT;
  std::optional<Eigen::Vector3d> rate_uT_per_h;
};
[[nodiscard]] DriftSummary summarise_drift(const std::vector<std::pair<double, Eigen::Vector3d>>& track);

}  // namespace hh::analysis
