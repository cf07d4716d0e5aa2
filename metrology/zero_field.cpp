// SPDX-License-Identifier: MIT
#include "metrology/zero_field.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace hh::metrology {

ZeroField zero_field_offset(const Samples& raw, const Samples& raw_sigma, const Samples& commanded,
                            const FitParams& cal, const Matrix12d& cov) {
  const Eigen::Index m = raw.cols();
  if (m == 0) throw std::invalid_argument("zero-field offset: no null steps");
  if (raw_sigma.cols() != m || commanded.cols() != m)
    throw std::invalid_argument("zero-field offset: raw, raw sigma and commanded have " + std::to_string(m) + ", " +
                                std::to_string(raw_sigma.cols()) + " and " + std::to_string(commanded.cols()) +
                                " null steps");
  if (!raw.allFinite() || !raw_sigma.allFinite() || !commanded.allFinite())
    throw std::invalid_argument("zero-field offset: a null step's value is not finite");
  const Samples h = (cal.Kc * raw).colwise() + cal.bc;
  const Eigen::Vector3d offset = (h - commanded).rowwise().mean();
  const Eigen::Vector3d raw_mean = raw.rowwise().mean();
  const Eigen::Vector3d var_mean = raw_sigma.cwiseAbs2().rowwise().sum() / static_cast<double>(m * m);
  Eigen::Matrix<double, 3, 12> J = Eigen::Matrix<double, 3, 12>::Zero();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) J(r, kc_index(r, c)) = raw_mean[c];
    J(r, bc_index(r)) = 1;
  }
  const Eigen::Matrix3d c = cal.Kc * var_mean.asDiagonal() * cal.Kc.transpose() + J * cov * J.transpose();
  ZeroField z;
  z.offset_nT = offset * 1e3;
  z.sigma_nT = c.diagonal().cwiseMax(0.0).cwiseSqrt() * 1e3;
  z.steps = m;
  return z;
}

}  // namespace hh::metrology
