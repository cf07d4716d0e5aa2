// SPDX-License-Identifier: MIT
#pragma once
// Value types of the calibration library. Convention of the diagonal ellipsoid method of Hu et al. 2019, as
// used by UNLP for USAT-1: raw = K·h + b; calibrated h = Kc·raw + bc; |h| = H0. Fields in µT.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vocabulary/model.hpp"

namespace hh::calib {

// Samples as columns: 3 x N, µT.
using Samples = Eigen::Matrix3Xd;

// The model vocabulary (vocabulary/model.hpp). calibrate() fits the ellipsoid models: diagonal (Hu et al. 2019:
// axis-aligned ellipsoid, plain algebraic least squares, no refinement), full (cross terms, refined on the
// geometric residual) and automatic (either, chosen by BIC on refined geometric residuals).
using hh::Model;

struct CalibrationOptions {
  Model model = Model::full;
  // H0 fixed to the commanded magnitude: the absolute scale is recovered.
  std::optional<double> field_magnitude_uT;
  // Or each sample's known |B| (µT; one per sample, e.g. a cage's commanded magnitude or a scalar reference):
  // every residual is |Kc·raw + bc| − |B|ᵢ, and the absolute scale is recovered. Exclusive with the above.
  Eigen::VectorXd field_magnitudes_uT;
  // Flag and exclude gross outliers (robust scale from the median absolute deviation).
  bool robust = false;
  // Known per-axis noise of the raw samples: enables the chi-square adequacy test, and is the noise used
  // for the predicted sigmas (otherwise the residual RMS is used).
  std::optional<double> noise_sigma_uT;
  // Refuse when the coverage factor is below this.
  std::optional<double> min_coverage;
  // Compute the Qhull coverage factor (costs a hull of all used samples).
  bool compute_coverage = true;
};

struct CalibrationResult {
  Model model = Model::full;          // as requested
  Model fitted_model = Model::full;   // what Kc is: diagonal or full (auto's choice)
  bool known_magnitude = false;       // H0 was fixed to options.field_magnitude_uT, or per sample
  bool per_sample_magnitude = false;  // the residuals are against options.field_magnitudes_uT (H0: their mean)
  Eigen::Matrix3d Kc = Eigen::Matrix3d::Identity();
  Eigen::Vector3d bc = Eigen::Vector3d::Zero();  // µT
  double H0 = 0;                                 // µT
  std::size_t n_samples = 0;
  std::size_t n_used = 0;
  std::vector<std::size_t> outliers;                   // 0-based sample indices excluded by the robust fit
  std::optional<double> coverage;                      // hull volume of calibrated samples / (4/3 pi H0^3)
  double residual_rms_uT = 0;                          // of |Kc raw + bc| - H0 over used samples
  double residual_max_uT = 0;                          // max |.| of the same
  Eigen::Matrix3d sigma_Kc = Eigen::Matrix3d::Zero();  // 1 sigma per entry (0 where the model fixes it)
  Eigen::Vector3d sigma_bc = Eigen::Vector3d::Zero();  // µT
  double sigma_H0 = 0;                                 // µT (0 when H0 is given)
  Eigen::Vector3d predicted_sigma_offset_nT = Eigen::Vector3d::Zero();
  Eigen::Vector3d predicted_sigma_scale_ppm = Eigen::Vector3d::Zero();
  double predicted_noise_uT = 0;         // the noise the predicted sigmas assume
  std::optional<double> chi2_p;          // P(chi2 >= observed) with --noise-sigma, else empty
  std::optional<std::string> selection;  // auto's reason, else empty
  std::vector<std::string> warnings;
  // Derived, for reports: the ellipsoid in raw space.
  Eigen::Vector3d centre_uT = Eigen::Vector3d::Zero();     // hard-iron offset: raw at h = 0
  Eigen::Vector3d semi_axes_uT = Eigen::Vector3d::Zero();  // sorted ascending
  int iterations = 0;                                      // Levenberg-Marquardt iterations (0 for diagonal)
};

}  // namespace hh::calib
