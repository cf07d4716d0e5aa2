// SPDX-License-Identifier: MIT
#include "calib/data_checks.hpp"

#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>

#include "calib/errors.hpp"
#include "calib/numeric_format.hpp"

namespace hh::calib {
namespace {

// Principal axes of the sample scatter, variances ascending.
Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> principal_axes(const Samples& raw) {
  // One pass, no copy of the samples: moments about the first sample (which keeps the subtraction below
  // well conditioned), then the covariance about the mean.
  const Eigen::Vector3d origin = raw.col(0);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (Eigen::Index i = 0; i < raw.cols(); ++i) {
    const Eigen::Vector3d d = raw.col(i) - origin;
    sum += d;
    second.noalias() += d * d.transpose();
  }
  const double n = static_cast<double>(raw.cols());
  const Eigen::Vector3d mean = sum / n;
  const Eigen::Matrix3d cov = second / n - mean * mean.transpose();
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov);
}

double ratio_of(const Eigen::Vector3d& variances) {
  const Eigen::Vector3d l = variances.cwiseMax(0.0);
  return l[2] > 0 ? std::sqrt(l[0] / l[2]) : 0.0;
}

}  // namespace

double thickness_ratio(const Samples& raw) { return ratio_of(principal_axes(raw).eigenvalues()); }

void check_samples(const Samples& raw, int parameters) {
  check_finite(raw);
  check_count_and_shape(raw, parameters);
}

void check_finite(const Samples& raw) {
  if (raw.allFinite()) return;
  for (Eigen::Index i = 0; i < raw.cols(); ++i)
    if (!raw.col(i).allFinite())
      throw CalibrationRefused("sample " + std::to_string(i) + " (0-based) has a non-finite value");
}

void check_count_and_shape(const Samples& raw, int parameters) {
  if (raw.cols() <= parameters)
    throw CalibrationRefused("the model has " + std::to_string(parameters) + " parameters and needs more than " +
                             std::to_string(parameters) + " samples; got " + std::to_string(raw.cols()));
  const auto axes = principal_axes(raw);
  const Eigen::Vector3d l = axes.eigenvalues().cwiseMax(0.0);
  if (ratio_of(l) < kMinThicknessRatio)
    throw CalibrationRefused("the samples are planar: their spread normal to the plane " +
                             fmt_vec(axes.eigenvectors().col(0), 3) + " is " + fmt_g(std::sqrt(l[0]), 3) +
                             " µT RMS against " + fmt_g(std::sqrt(l[2]), 3) +
                             " µT in the plane (rotation about one axis only?): the offset and scale normal to "
                             "the plane are not determined");
}

}  // namespace hh::calib
