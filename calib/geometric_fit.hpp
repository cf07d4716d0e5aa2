// SPDX-License-Identifier: MIT
#pragma once
// Levenberg–Marquardt refinement of a calibration on the geometric residual r = |Kc·raw + bc| − H0, with H0
// held fixed (it is either the commanded magnitude, or a gauge that normalise_scale() removes afterwards).
#include <Eigen/Core>

#include "calib/types.hpp"

namespace hh::calib {

// Which entries of Kc are free: the three diagonal ones (axis-aligned ellipsoid; 6 parameters with bc) or
// the six of a symmetric matrix (full ellipsoid; 9 parameters with bc). Kc is kept symmetric because a
// magnitude-only fit cannot see a rotation.
enum class Shape { diagonal, symmetric };

[[nodiscard]] constexpr int parameter_count(Shape shape) { return shape == Shape::diagonal ? 6 : 9; }

// The radius each residual is measured against: one H0, or a known magnitude per sample (µT).
struct Radius {
  Radius(double h0) : nominal(h0) {}  // NOLINT(google-explicit-constructor): a plain H0 is the common case
  Radius(double h0, const Eigen::VectorXd& magnitudes) : nominal(h0), per_sample(&magnitudes) {}
  double nominal;                               // H0, or the mean of the per-sample magnitudes
  const Eigen::VectorXd* per_sample = nullptr;  // one per column of the samples, or none
  [[nodiscard]] double operator[](Eigen::Index i) const { return per_sample ? (*per_sample)[i] : nominal; }
};

using Params = Eigen::Matrix<double, 9, 1>;  // first parameter_count(shape) entries used
using Normal = Eigen::Matrix<double, 9, 9>;

// Parameter order: diagonal → (k11, k22, k33, b1, b2, b3); symmetric → (k11, k22, k33, k12, k13, k23, b1, b2, b3).
[[nodiscard]] Params pack(Shape shape, const Eigen::Matrix3d& Kc, const Eigen::Vector3d& bc);
void unpack(Shape shape, const Params& p, Eigen::Matrix3d& Kc, Eigen::Vector3d& bc);

// Gauss–Newton normal equations at a point: JᵀJ, Jᵀr and the residual sum of squares.
struct NormalEquations {
  Normal JtJ = Normal::Zero();
  Params Jtr = Params::Zero();
  double rss = 0;
};
[[nodiscard]] NormalEquations normal_equations(const Samples& raw, Shape shape, const Eigen::Matrix3d& Kc,
                                               const Eigen::Vector3d& bc, const Radius& H0);

// The noise-propagation weights for the covariance: raw noise of per-axis variance σ² reaches the residual
// with variance σ²·wᵢ, wᵢ = |Kcᵀuᵢ|² (uᵢ the calibrated direction). Returns Σ wᵢ JᵢᵀJᵢ and Σ wᵢ.
struct NoiseWeights {
  Normal JtWJ = Normal::Zero();
  double sum_w = 0;
};
[[nodiscard]] NoiseWeights noise_weights(const Samples& raw, Shape shape, const Eigen::Matrix3d& Kc,
                                         const Eigen::Vector3d& bc);

struct GeometricFit {
  Eigen::Matrix3d Kc;
  Eigen::Vector3d bc;
  double H0;
  double rss;
  int iterations;
  bool converged;
};
[[nodiscard]] GeometricFit refine_geometric(const Samples& raw, Shape shape, const Eigen::Matrix3d& Kc0,
                                            const Eigen::Vector3d& bc0, const Radius& H0, int max_iterations = 100);

// Residuals |Kc·raw + bc| − H0 of every sample (H0 per sample when the magnitudes are).
[[nodiscard]] Eigen::VectorXd residuals(const Samples& raw, const Eigen::Matrix3d& Kc, const Eigen::Vector3d& bc,
                                        const Radius& H0);

// The published convention H0 = mean semi-axis: for symmetric positive-definite Kc the semi-axes are H0/λᵢ(Kc),
// so scale (Kc, bc, H0) by c = mean(1/λᵢ). The ellipsoid and the calibrated directions are unchanged.
struct Scaled {
  Eigen::Matrix3d Kc;
  Eigen::Vector3d bc;
  double H0;
};
[[nodiscard]] Scaled normalise_scale(const Eigen::Matrix3d& Kc, const Eigen::Vector3d& bc, double H0);

}  // namespace hh::calib
