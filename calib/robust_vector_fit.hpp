// SPDX-License-Identifier: MIT
#pragma once
// The robust vector fits: the machinery of the robust ellipsoid fit (robust_start.hpp, robust_scale.hpp) for
// samples that each carry a reference vector B, so that h = Kc·raw + bc (+ temperature terms) should equal B.
//
// 1. Least median of squares (Rousseeuw 1984) over random minimal subsets (as in RANSAC, Fischler & Bolles
//    1981): 4 samples determine Kc and bc exactly (8 with the temperature terms); the candidate whose median
//    of |h − B|² is smallest wins, so no fit of all samples is made and outliers cannot move the start.
// 2. First inliers: |h − B|² within the χ²(3) quantile of the same coverage as 2.5σ in one dimension, in units
//    of the LMedS scale.
// 3. Iterated trimming: fit the inliers with fit_vector (fit_vector_with_temperature), flag every sample with
//    an axis of h − B beyond outlier_threshold(3N) robust sigmas (1.4826·MAD of the inliers on that axis),
//    refit, until the flagged set is stable.
#include <cstddef>
#include <optional>

#include <Eigen/Core>

#include "calib/temperature_vector_fit.hpp"
#include "calib/types.hpp"
#include "calib/vector_fit.hpp"

namespace hh::calib {

// fit_vector on the samples the screening keeps; `outliers` lists the others (0-based), n_samples counts all
// and n_used the kept. Throws CalibrationRefused as fit_vector does, and when fewer than half the samples
// (or no more than the parameters) agree with one calibration.
[[nodiscard]] VectorCalibration fit_vector_robust(const Samples& raw, const Samples& reference);

// The same for the temperature fit; T0 defaults to the mean temperature of the kept samples.
[[nodiscard]] TemperatureCalibration fit_vector_with_temperature_robust(
    const Samples& raw, const Samples& reference, const Eigen::VectorXd& temperature_C,
    std::optional<double> reference_temperature_C);

// Random minimal subsets tried: 4-sample subsets, all good in at least one of 500 with probability
// 1 − 1e-14 at 50 % contamination; 8-sample subsets, 1000 tries, 1 − 1e-7 at 40 %.
inline constexpr int kVectorTrials = 500;
inline constexpr int kTemperatureVectorTrials = 1000;

}  // namespace hh::calib
