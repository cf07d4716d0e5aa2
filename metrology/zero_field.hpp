// SPDX-License-Identifier: MIT
#pragma once
// The zero-field offset: the calibrated reading at the null steps (commanded field ≈ 0) minus the commanded
// field, i.e. how well the fitted bc holds where the fit points never were.
#include <Eigen/Core>

#include "metrology/parameters.hpp"

namespace hh::metrology {

struct ZeroField {
  Eigen::Vector3d offset_nT = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_nT = Eigen::Vector3d::Zero();
  Eigen::Index steps = 0;
};

// raw_uT, raw_sigma_uT (standard errors of the dwell means) and commanded_uT: 3 x M null steps. The offset
// is the mean of Kc·raw + bc − B over them; its σ combines the null readings' standard errors seen through
// Kc and the parameter covariance at the mean raw reading. Pass the covariance of the sources that do not
// cancel in a comparison against the same commanded fields (noise and drift): the cage's own errors move
// bc and the commanded null field together. Throws std::invalid_argument for no steps or mismatched sizes.
[[nodiscard]] ZeroField zero_field_offset(const Samples& raw_uT, const Samples& raw_sigma_uT,
                                          const Samples& commanded_uT, const FitParams& calibration,
                                          const Matrix12d& parameter_covariance);

}  // namespace hh::metrology
