// SPDX-License-Identifier: MIT
#pragma once
// The expanded uncertainty (k = 2, GUM 6.2) of one calibrated reading h = Kc·raw + bc: from the total
// covariance of (Kc, bc) and the noise of a single raw reading, Cov(h) = J·Σθ·Jᵀ + Kc·diag(σ²)·Kcᵀ with
// J = ∂h/∂θ at the reading. Then, per field:
//   vector:    U = 2·√tr Cov(h)            (the RMS vector error, doubled; its coverage of |δh| is ≥ 95 %)
//   magnitude: U = 2·√(uᵀ Cov(h) u),  u = h/|h|
//   angle:     U = 2·√tr(P Cov(h) P)/|h|,  P = I − uuᵀ (the transverse part), in degrees.
// Over a set of fields the figures are quadratic means over the set.
#include <optional>
#include <string>

#include <Eigen/Core>

#include "metrology/parameters.hpp"

namespace hh::metrology {

// What the accuracy claim rests on. A reference makes it traceable; a stated cage uncertainty makes it
// include the cage; neither leaves it relative to the configured cage.
struct AccuracyBasis {
  std::optional<std::string> reference;                // e.g. "Overhauser GSM-19 serial 1234"
  std::optional<std::string> cage_uncertainty_source;  // e.g. "characterisation run 2026-11-02"
  // The joint model: the cage was measured against the reference with the sensor; only the orientation of the cage
  // frame rests on the cage's statement (cage_uncertainty_source, when stated).
  bool joint = false;
};

struct ReadingAccuracy {
  double vector_U95_uT = 0;
  double magnitude_U95_uT = 0;
  double angle_U95_deg = 0;
  std::string basis;  // one sentence: what the claim rests on, k = 2, and over which fields
  Eigen::VectorXd vector_U95_per_field_uT;
};

// Over the given true fields (3 x M, µT; e.g. the hold-out set points' commanded fields). `fields_label`
// names them in the basis sentence ("hold-out set points"). raw_noise_sigma_uT: per-axis σ of one raw
// reading. Throws std::invalid_argument for an empty set, a zero field, or negative/non-finite σ.
[[nodiscard]] ReadingAccuracy reading_accuracy(const FitParams& calibration, const Matrix12d& parameter_covariance,
                                               const Eigen::Vector3d& raw_noise_sigma_uT, const Samples& fields_uT,
                                               const AccuracyBasis& basis,
                                               const std::string& fields_label = "fields");

// For a typical field of magnitude |B|: over `directions` directions spread evenly on the sphere (a
// Fibonacci lattice).
[[nodiscard]] ReadingAccuracy reading_accuracy_at_magnitude(const FitParams& calibration,
                                                            const Matrix12d& parameter_covariance,
                                                            const Eigen::Vector3d& raw_noise_sigma_uT,
                                                            double magnitude_uT, const AccuracyBasis& basis,
                                                            int directions = 200);

// Unit vectors, 3 x n, evenly spread over the sphere.
[[nodiscard]] Samples fibonacci_directions(int n);

// The basis sentence alone.
[[nodiscard]] std::string basis_sentence(const AccuracyBasis& basis, const std::string& over);

}  // namespace hh::metrology
