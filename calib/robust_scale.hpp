// SPDX-License-Identifier: MIT
#pragma once
// Robust statistics for outlier screening.
#include <cstddef>

#include <Eigen/Core>

namespace hh::calib {

// Median of the values (copied; the input is untouched).
[[nodiscard]] double median(const Eigen::VectorXd& values);
// The same, reordering `values`.
[[nodiscard]] double median_in_place(Eigen::VectorXd& values);

// 1.4826 · median(|r − median(r)|): the standard deviation for Gaussian residuals, unmoved by a few gross
// outliers.
[[nodiscard]] double mad_sigma(const Eigen::VectorXd& residuals);

// Samples whose residual lies beyond outlier_threshold(N) robust sigmas are outliers: the two-sided Gaussian
// quantile at which N good samples give one false flag in 1/kFalseFlagRate data sets (a Bonferroni bound),
// and never below kOutlierSigmas. At N = 2500 it is 5.1σ; spikes of tens of µT lie hundreds of σ out.
inline constexpr double kOutlierSigmas = 4.0;
inline constexpr double kFalseFlagRate = 1e-3;
[[nodiscard]] double outlier_threshold(std::size_t n);

}  // namespace hh::calib
