// SPDX-License-Identifier: MIT
#include "analysis/dwell_mean.hpp"

#include <cmath>

namespace hh::analysis {

Eigen::Vector3d DwellMean::sigma_of_mean() const {
  if (n < 2) return Eigen::Vector3d::Zero();
  const auto N = static_cast<double>(n);
  return (sum_squares / (N - 1) / N).cwiseSqrt();
}

DwellMean dwell_mean(const std::vector<Eigen::Vector3d>& samples, std::size_t first, std::size_t last) {
  DwellMean d;
  d.n = last > first ? last - first : 0;
  if (d.n == 0) return d;
  for (std::size_t i = first; i < last; ++i) d.mean += samples[i];
  d.mean /= static_cast<double>(d.n);
  for (std::size_t i = first; i < last; ++i) d.sum_squares += (samples[i] - d.mean).cwiseAbs2();
  return d;
}

}  // namespace hh::analysis
