#pragma once
// Robust statistics for outlier screening.
#include <Eigen/Core>

namespace hh::calib {

// Median of the values (copied; the input is untouched).
[[nodiscard]] double median(const Eigen::VectorXd& values);
// The same, reordering `values`.
[[nodiscard]] double median_in_place(Eigen::VectorXd& values);

// 1.4826 · median(|r − median(r)|): the standard deviation for Gaussian residuals, unmoved by a few gross
// outliers.
[[nodiscard]] double mad_sigma(const Eigen::VectorXd& residuals);

// Samples whose residual lies beyond this many robust sigmas are outliers. For Gaussian noise 4σ flags
// 6e-5 of good samples; spikes of tens of µT lie hundreds of σ out.
inline constexpr double kOutlierSigmas = 4.0;

}  // namespace hh::calib
