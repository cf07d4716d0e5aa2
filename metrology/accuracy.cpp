// SPDX-License-Identifier: MIT
#include "metrology/accuracy.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

#include <Eigen/LU>

namespace hh::metrology {
namespace {

std::string fmt(double v, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

struct PerField {
  double vector_var, magnitude_var, transverse_var, norm;
};

PerField per_field(const FitParams& cal, const Eigen::Matrix3d& Kc_inv, const Matrix12d& cov,
                   const Eigen::Matrix3d& noise, const Eigen::Vector3d& B) {
  const Eigen::Vector3d raw = Kc_inv * (B - cal.bc);
  Eigen::Matrix<double, 3, 12> J = Eigen::Matrix<double, 3, 12>::Zero();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) J(r, kc_index(r, c)) = raw[c];
    J(r, bc_index(r)) = 1;
  }
  const Eigen::Matrix3d cov_h = J * cov * J.transpose() + noise;
  const double norm = B.norm();
  const Eigen::Vector3d u = B / norm;
  const double magnitude_var = u.dot(cov_h * u);
  return {cov_h.trace(), magnitude_var, cov_h.trace() - magnitude_var, norm};
}

ReadingAccuracy accuracy_over(const FitParams& cal, const Matrix12d& cov, const Eigen::Vector3d& sigma,
                              const Samples& fields, const AccuracyBasis& basis, const std::string& over) {
  if (fields.cols() == 0) throw std::invalid_argument("reading accuracy: no fields given");
  if (!fields.allFinite()) throw std::invalid_argument("reading accuracy: a field is not finite");
  for (int a = 0; a < 3; ++a)
    if (!(std::isfinite(sigma[a]) && sigma[a] >= 0))
      throw std::invalid_argument("reading accuracy: raw noise sigma must be finite and >= 0, got " +
                                  fmt(sigma[a], 6));
  if (!cov.allFinite()) throw std::invalid_argument("reading accuracy: the parameter covariance is not finite");
  const Eigen::Matrix3d Kc_inv = cal.Kc.inverse();
  const Eigen::Matrix3d noise = cal.Kc * sigma.cwiseAbs2().asDiagonal() * cal.Kc.transpose();
  ReadingAccuracy out;
  out.vector_U95_per_field_uT.resize(fields.cols());
  double v = 0, m = 0, angle = 0;
  for (Eigen::Index i = 0; i < fields.cols(); ++i) {
    if (!(fields.col(i).norm() > 0))
      throw std::invalid_argument("reading accuracy: field " + std::to_string(i) + " is zero (no direction)");
    const PerField f = per_field(cal, Kc_inv, cov, noise, fields.col(i));
    out.vector_U95_per_field_uT[i] = 2 * std::sqrt(f.vector_var);
    v += f.vector_var;
    m += f.magnitude_var;
    angle += f.transverse_var / (f.norm * f.norm);
  }
  const double n = static_cast<double>(fields.cols());
  out.vector_U95_uT = 2 * std::sqrt(v / n);
  out.magnitude_U95_uT = 2 * std::sqrt(m / n);
  out.angle_U95_deg = 2 * std::sqrt(angle / n) * 180.0 / std::numbers::pi;
  out.basis = basis_sentence(basis, over);
  return out;
}

}  // namespace

std::string basis_sentence(const AccuracyBasis& basis, const std::string& over) {
  std::string s;
  if (basis.reference && basis.joint) {
    s = "Traceable to scalar reference " + *basis.reference +
        " (cage and sensors fitted together); the cage frame's "
        "orientation rests on " +
        (basis.cage_uncertainty_source ? "the stated cage uncertainty from " + *basis.cage_uncertainty_source
                                       : std::string("the configured cage (no stated uncertainty)"));
  } else if (basis.reference) {
    s = "Traceable to scalar reference " + *basis.reference;
    if (basis.cage_uncertainty_source)
      s += "; includes the stated cage uncertainty from " + *basis.cage_uncertainty_source;
  } else if (basis.cage_uncertainty_source) {
    s = "Includes the stated cage uncertainty from " + *basis.cage_uncertainty_source;
  } else {
    s = "Relative to the configured cage (no stated uncertainty)";
  }
  return s + "; expanded uncertainty k = 2, " + over + ".";
}

Samples fibonacci_directions(int n) {
  if (n < 1)
    throw std::invalid_argument("fibonacci_directions: need at least one direction, got " + std::to_string(n));
  Samples d(3, n);
  const double golden = std::numbers::pi * (3 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1 - (2 * i + 1) / static_cast<double>(n);
    const double r = std::sqrt(std::max(0.0, 1 - z * z));
    d.col(i) << r * std::cos(golden * i), r * std::sin(golden * i), z;
  }
  return d;
}

ReadingAccuracy reading_accuracy(const FitParams& calibration, const Matrix12d& parameter_covariance,
                                 const Eigen::Vector3d& raw_noise_sigma_uT, const Samples& fields_uT,
                                 const AccuracyBasis& basis, const std::string& fields_label) {
  const double rms = fields_uT.cols() > 0 ? std::sqrt(fields_uT.colwise().squaredNorm().mean()) : 0.0;
  return accuracy_over(calibration, parameter_covariance, raw_noise_sigma_uT, fields_uT, basis,
                       "quadratic mean over " + std::to_string(fields_uT.cols()) + " " + fields_label + " (RMS |B| " +
                           fmt(rms, 4) + " µT)");
}

ReadingAccuracy reading_accuracy_at_magnitude(const FitParams& calibration, const Matrix12d& parameter_covariance,
                                              const Eigen::Vector3d& raw_noise_sigma_uT, double magnitude_uT,
                                              const AccuracyBasis& basis, int directions) {
  if (!(std::isfinite(magnitude_uT) && magnitude_uT > 0))
    throw std::invalid_argument("reading accuracy: the typical field magnitude must be > 0 µT, got " +
                                fmt(magnitude_uT, 6));
  return accuracy_over(
      calibration, parameter_covariance, raw_noise_sigma_uT, magnitude_uT * fibonacci_directions(directions), basis,
      "quadratic mean over " + std::to_string(directions) + " directions at |B| = " + fmt(magnitude_uT, 4) + " µT");
}

}  // namespace hh::metrology
