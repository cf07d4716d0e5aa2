// SPDX-License-Identifier: MIT
#pragma once
// The mean of a run of samples (a dwell, or a part of one) and its standard error per axis.
#include <cstddef>
#include <vector>

#include <Eigen/Core>

namespace hh::analysis {

struct DwellMean {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_squares = Eigen::Vector3d::Zero();  // Σ (x − mean)² per axis
  std::size_t n = 0;
  // Standard error of the mean per axis (zero with fewer than two samples).
  [[nodiscard]] Eigen::Vector3d sigma_of_mean() const;
};

// Samples [first, last) of `samples`.
[[nodiscard]] DwellMean dwell_mean(const std::vector<Eigen::Vector3d>& samples, std::size_t first, std::size_t last);
[[nodiscard]] inline DwellMean dwell_mean(const std::vector<Eigen::Vector3d>& samples) {
  return dwell_mean(samples, 0, samples.size());
}

}  // namespace hh::analysis
