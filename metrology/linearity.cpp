// SPDX-License-Identifier: MIT
#include "metrology/linearity.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

namespace hh::metrology {
namespace {

struct Line {
  double a, b, sigma_b;
};

// Weighted least squares y = a + b·x with 1σ per point.
Line fit_line(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& s) {
  Eigen::Matrix2d n = Eigen::Matrix2d::Zero();
  Eigen::Vector2d r = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double w = 1 / (s[i] * s[i]);
    const Eigen::Vector2d row(1, x[i]);
    n += w * row * row.transpose();
    r += w * row * y[i];
  }
  const Eigen::Matrix2d cov = n.inverse();
  const Eigen::Vector2d p = cov * r;
  return {p[0], p[1], std::sqrt(cov(1, 1))};
}

}  // namespace

std::vector<MagnitudeStep> magnitude_steps(const Samples& commanded, const Samples& calibrated,
                                           const Samples& sigma) {
  if (calibrated.cols() != commanded.cols() || sigma.cols() != commanded.cols())
    throw std::invalid_argument("magnitude steps: commanded, calibrated and sigma have " +
                                std::to_string(commanded.cols()) + ", " + std::to_string(calibrated.cols()) +
                                " and " + std::to_string(sigma.cols()) + " set points");
  std::vector<MagnitudeStep> out;
  for (Eigen::Index i = 0; i < commanded.cols(); ++i) {
    const Eigen::Vector3d h = calibrated.col(i);
    const double norm = h.norm();
    const Eigen::Vector3d u = norm > 0 ? Eigen::Vector3d(h / norm) : Eigen::Vector3d::Zero();
    const double s = std::sqrt(u.dot(sigma.col(i).cwiseAbs2().asDiagonal() * u));
    out.push_back({commanded.col(i).norm(), norm, s});
  }
  return out;
}

Linearity linearity(const std::vector<MagnitudeStep>& steps, double tolerance_relative) {
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const MagnitudeStep& s = steps[i];
    if (!(std::isfinite(s.commanded_uT) && s.commanded_uT > 0 && std::isfinite(s.measured_uT)))
      throw std::invalid_argument("linearity: step " + std::to_string(i) + " has commanded magnitude " +
                                  std::to_string(s.commanded_uT) + " µT and measured " +
                                  std::to_string(s.measured_uT) + " µT (need a finite commanded magnitude > 0)");
    if (!(std::isfinite(s.sigma_uT) && s.sigma_uT > 0))
      throw std::invalid_argument("linearity: step " + std::to_string(i) + " has sigma " +
                                  std::to_string(s.sigma_uT) + " µT (need > 0)");
  }
  std::vector<MagnitudeStep> sorted = steps;
  std::sort(sorted.begin(), sorted.end(),
            [](const MagnitudeStep& a, const MagnitudeStep& b) { return a.commanded_uT < b.commanded_uT; });
  Linearity out;
  std::vector<double> mags, meas, meas_sigma;
  for (std::size_t i = 0; i < sorted.size();) {
    const double first = sorted[i].commanded_uT;
    double sw = 0, swe = 0, sm = 0;
    std::size_t j = i;
    for (; j < sorted.size() && sorted[j].commanded_uT <= first * (1 + tolerance_relative); ++j) {
      const double e = sorted[j].measured_uT / sorted[j].commanded_uT - 1;
      const double se = sorted[j].sigma_uT / sorted[j].commanded_uT;
      sw += 1 / (se * se);
      swe += e / (se * se);
      sm += sorted[j].commanded_uT;
    }
    const double M = sm / static_cast<double>(j - i);
    const double e = swe / sw, se = 1 / std::sqrt(sw);
    out.magnitudes_uT.push_back(M);
    out.scale_error_ppm.push_back(e * 1e6);
    out.scale_error_sigma_ppm.push_back(se * 1e6);
    mags.push_back(M);
    meas.push_back(M * (1 + e));
    meas_sigma.push_back(M * se);
    i = j;
  }
  if (mags.size() < 2)
    throw std::invalid_argument("linearity: needs at least two distinct commanded magnitudes, got " +
                                std::to_string(mags.size()));
  const Line trend = fit_line(mags, out.scale_error_ppm, out.scale_error_sigma_ppm);
  out.slope_ppm_per_10uT = trend.b * 10;
  out.slope_sigma_ppm_per_10uT = trend.sigma_b * 10;
  const Line transfer = fit_line(mags, meas, meas_sigma);
  for (std::size_t k = 0; k < mags.size(); ++k)
    out.max_deviation_nT =
        std::max(out.max_deviation_nT, std::abs(meas[k] - (transfer.a + transfer.b * mags[k])) * 1e3);
  return out;
}

}  // namespace hh::metrology
