// SPDX-License-Identifier: MIT
#pragma once
// A dwell's level in each of its thirds, with the mains pickup and ripple removed where the run spread its sample
// instants over the mains phase (scenarios::sample_instants_s). A third then sees only part of the phase, so its
// plain mean carries pickup that the whole dwell averages out. Per axis, least squares on the whole dwell:
//   y = Σ_j ℓ_j·[sample in third j] (+ sin/cos of the mains frequency and of twice it at the instants);
// the levels ℓ (first, middle, last) and their covariance σ²·(XᵀX)⁻¹, σ² from the residuals. Without the mains
// columns the levels are the thirds' means. The settle check compares the first and last levels, the ambient
// steps use the last (the coils were just switched off).
#include <optional>
#include <vector>

#include <Eigen/Core>

namespace hh::analysis {

struct DwellThirds {
  Eigen::Matrix3d level = Eigen::Matrix3d::Zero();  // columns: first, middle, last third; rows: axis (µT)
  Eigen::Matrix3d factor = Eigen::Matrix3d::Zero();  // (XᵀX)⁻¹ of the three levels: cov(ℓ_i, ℓ_j) = σ²·factor(i, j)
  Eigen::Vector3d ss = Eigen::Vector3d::Zero();  // residual sum of squares per axis (µT²)
  int dof = 0;                                   // samples − fitted columns
  bool mains_removed = false;
  // First − last third, and the factor of its variance (var = σ²·difference_factor() per axis).
  [[nodiscard]] Eigen::Vector3d difference() const { return level.col(0) - level.col(2); }
  [[nodiscard]] double difference_factor() const { return factor(0, 0) + factor(2, 2) - 2 * factor(0, 2); }
  // The dwell's own σ per axis from its residuals (zero without degrees of freedom).
  [[nodiscard]] Eigen::Vector3d sigma() const;
};

// samples and times_s in time order, one instant per sample (times_s may be empty: no mains columns);
// mains_hz 0: none. std::nullopt with fewer than 6 samples. The mains columns are left out where the instants
// cannot separate them from the thirds (one mains phase, or too few samples).
[[nodiscard]] std::optional<DwellThirds> dwell_thirds(const std::vector<Eigen::Vector3d>& samples,
                                                      const std::vector<double>& times_s, double mains_hz);

}  // namespace hh::analysis
