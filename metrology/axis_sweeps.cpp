// SPDX-License-Identifier: MIT
#include "metrology/axis_sweeps.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

namespace hh::metrology {
namespace {

constexpr const char* kAxis[] = {"x", "y", "z"};

// Slope vector of y = c + v·s by least squares.
Eigen::Vector3d slope(const Samples& y, const Eigen::VectorXd& s) {
  const Eigen::VectorXd sc = s.array() - s.mean();
  const double sxx = sc.squaredNorm();
  return (y.colwise() - y.rowwise().mean()) * sc / sxx;
}

double angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

}  // namespace

AxisSweepScores axis_sweep_scores(const std::array<AxisSweep, 3>& sweeps) {
  std::array<Eigen::Vector3d, 3> v, w;
  AxisSweepScores out;
  for (int a = 0; a < 3; ++a) {
    const AxisSweep& sw = sweeps[static_cast<std::size_t>(a)];
    if (sw.commanded_uT.cols() != sw.calibrated_uT.cols())
      throw std::invalid_argument(std::string("axis sweep ") + kAxis[a] + ": " +
                                  std::to_string(sw.commanded_uT.cols()) + " commanded and " +
                                  std::to_string(sw.calibrated_uT.cols()) + " calibrated fields");
    const Eigen::VectorXd s = sw.commanded_uT.row(a).transpose();
    if (s.size() < 2 || !(s.maxCoeff() - s.minCoeff() > 0) || !sw.commanded_uT.allFinite() ||
        !sw.calibrated_uT.allFinite())
      throw std::invalid_argument(std::string("axis sweep ") + kAxis[a] +
                                  ": needs at least two distinct finite commanded values along the axis");
    v[static_cast<std::size_t>(a)] = slope(sw.calibrated_uT, s);
    w[static_cast<std::size_t>(a)] = slope(sw.commanded_uT, s);
    out.scale_error_ppm[a] =
        (v[static_cast<std::size_t>(a)].norm() / w[static_cast<std::size_t>(a)].norm() - 1) * 1e6;
  }
  constexpr double kArcsecPerRad = 180.0 / std::numbers::pi * 3600.0;
  constexpr int pairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};
  for (int k = 0; k < 3; ++k) {
    const auto i = static_cast<std::size_t>(pairs[k][0]), j = static_cast<std::size_t>(pairs[k][1]);
    out.orthogonality_arcsec[k] = (angle(v[i], v[j]) - angle(w[i], w[j])) * kArcsecPerRad;
  }
  return out;
}

}  // namespace hh::metrology
