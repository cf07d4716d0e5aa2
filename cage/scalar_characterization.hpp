// SPDX-License-Identifier: MIT
#pragma once
// Scalar characterisation of the cage: the coil constants and the angles between the coil axes from the total
// field |B| of a scalar (total-field) magnetometer alone, as observatories check their coil systems (Heilig et
// al. 2012, "Measuring the orthogonality error of coil systems") and as vector magnetometers are calibrated
// against a scalar reference (Merayo et al., Meas. Sci. Technol. 11 (2000) 120). With B = C·I + A,
//   |B|² = Iᵀ·G·I + 2·hᵀ·I + a,   G = CᵀC, h = CᵀA, a = |A|²,
// which is linear in the 10 unknowns (G symmetric: 6, h: 3, a: 1), so weighted linear least squares solves it
// with its covariance. |B| cannot see a rotation of the whole field: the coil matrix is returned in the
// orientation closest to the configured one, and that orientation is not part of its uncertainty.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cage/cage.hpp"
#include "cage/cage_config.hpp"

namespace hh::cage {

struct ScalarPoint {
  Eigen::Vector3d currents_A = Eigen::Vector3d::Zero();  // set (or read back) currents of the point
  double magnitude_uT = 0;                               // the reference's |B| (mean over the point)
  double sigma_uT = 0;                                   // its standard uncertainty (1σ), > 0
};

// The coil geometry |B| determines. Angle pairs in the order (x, y), (x, z), (y, z); the orthogonality error of
// a pair is its angle minus 90° (positive: the axes open wider than a right angle).
struct CoilGeometry {
  Eigen::Vector3d coil_constant_uT_per_A = Eigen::Vector3d::Zero();  // |C(:, j)|
  Eigen::Vector3d orthogonality_rad = Eigen::Vector3d::Zero();
};
[[nodiscard]] CoilGeometry coil_geometry(const Eigen::Matrix3d& coil_matrix_uT_per_A);

struct ScalarCoilFit {
  CoilGeometry geometry;
  // Covariance of (coil constants (µT/A), orthogonality (rad)), 6x6.
  Eigen::Matrix<double, 6, 6> geometry_covariance = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Vector3d coil_constant_sigma_uT_per_A = Eigen::Vector3d::Zero();
  Eigen::Vector3d orthogonality_sigma_rad = Eigen::Vector3d::Zero();
  // The coil matrix and ambient in the configured orientation, and their covariance (vec(C) row-major, then the
  // ambient; the gauge fixed as stated above).
  Eigen::Matrix3d matrix_uT_per_A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d ambient_uT = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 12, 12> model_covariance = Eigen::Matrix<double, 12, 12>::Zero();
  double chi2 = 0;  // of the |B|² residuals against the stated σ
  int dof = 0;
  double chi2_p = 1;
  // The covariances are scaled by max(1, chi2/dof): a scatter larger than stated widens them, never narrows.
  double scale_applied = 1;
  double residual_rms_nT = 0;  // of |B|
  int points = 0;
};

// Weighted least squares on |B|²; hh::InputError when fewer than 11 points, a σ <= 0, or the points do not
// determine the 10 parameters (too few directions), or the fitted CᵀC is not positive definite.
[[nodiscard]] ScalarCoilFit fit_scalar_coil_model(const std::vector<ScalarPoint>& points,
                                                  const Eigen::Matrix3d& configured_matrix_uT_per_A);

// The currents of a scalar characterisation: the vector characterisation's design (zero, each axis, each
// pair) plus the eight corners (±, ±, ±) scaled to the same field, so that all three axis pairs are crossed.
[[nodiscard]] std::vector<Eigen::Vector3d> scalar_characterization_design(const CageConfig& config,
                                                                          double current_fraction = 0.5,
                                                                          double field_fraction = 0.6);

// A scalar reference as the characterisation drives it (the instruments live in the sensors library; the
// caller binds one here).
struct ScalarSampler {
  std::string name;
  std::function<double()> read_uT;        // one reading of |B| (µT)
  std::function<void()> discard_pending;  // drop readings taken before now; may be empty
  // The |B| the configured cage predicts for the next readings, for the instrument's plausibility check
  // (a wrong unit, a column that is not the field); may be empty.
  std::function<void(double magnitude_uT)> expect_uT;
  double sigma_uT = 0;  // stated σ of one reading
};
using ScalarProgress = std::function<void(std::size_t done, std::size_t total, const ScalarPoint&)>;
// Drives the scalar design through the cage (the safety owner; everything checked before energising), averages
// `samples_per_point` readings per settled point (σ of the mean from the larger of the stated σ and the
// readings' own scatter) and de-energises at the end.
[[nodiscard]] std::vector<ScalarPoint> run_scalar_characterization(Cage& cage, ScalarSampler& reference,
                                                                   int samples_per_point, double current_fraction,
                                                                   const ScalarProgress& progress = {});

// The [uncertainty] statement of a scalar characterisation: σ of the matrix and ambient from the fit; the
// supplies' gain is inside the fitted matrix, their offset σ carries over from `previous`.
[[nodiscard]] CageUncertainty scalar_characterized_uncertainty(const ScalarCoilFit& fit,
                                                               const std::optional<CageUncertainty>& previous,
                                                               std::string source);

// One set point of a campaign as the consistency check sees it.
struct ScalarObservation {
  Eigen::Vector3d commanded_field_uT = Eigen::Vector3d::Zero();
  // The set (or read-back) currents when known; otherwise derived from the commanded field through the
  // configured model, with the supplies' quantisation as an extra uncertainty.
  std::optional<Eigen::Vector3d> currents_A;
  double reference_magnitude_uT = 0;
  double reference_sigma_uT = 0;  // the reference's stated uncertainty of this mean |B|
};

struct CageConsistency {
  Eigen::Vector3d coil_constant_error_ppm = Eigen::Vector3d::Zero();     // reference-implied minus configured
  Eigen::Vector3d coil_constant_sigma_ppm = Eigen::Vector3d::Zero();     // combined (fit and statement)
  Eigen::Vector3d orthogonality_error_arcsec = Eigen::Vector3d::Zero();  // pairs (x, y), (x, z), (y, z)
  Eigen::Vector3d orthogonality_sigma_arcsec = Eigen::Vector3d::Zero();
  double chi2 = 0;  // of the six errors against their combined covariance
  int dof = 6;
  double chi2_p = 1;
  bool consistent = false;  // chi2_p >= alpha
  bool uncertainty_stated = false;
  std::string basis;  // one sentence: what the judgement rests on
  ScalarCoilFit fit;
};

// Whether a scalar reference's |B| per set point agrees with the configured coil matrix within the cage's
// stated uncertainty (and the fit's own): the six geometry errors and their χ² with 6 degrees of freedom,
// judged at `alpha`. Without a stated uncertainty the configuration is taken as exact, and `basis` says so.
// `reference_scale_sigma`: the reference's own relative calibration σ, which scales all three implied coil
// constants together (a common term of their covariance).
[[nodiscard]] CageConsistency check_cage_consistency(const CageConfig& config,
                                                     const std::vector<ScalarObservation>& observations,
                                                     double alpha = 0.01, double reference_scale_sigma = 0);

}  // namespace hh::cage
