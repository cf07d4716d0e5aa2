// SPDX-License-Identifier: MIT
#include "cage/cage_uncertainty.hpp"

#include <cmath>
#include <sstream>

#include <fmt/format.h>

namespace hh::cage {
namespace {

Eigen::Vector3d non_negative_vec3(const TomlSection& s, std::string_view key) {
  const auto v = s.vec3(key);
  for (const double x : v)
    if (!std::isfinite(x) || x < 0) s.fail(key, fmt::format("uncertainties must be finite and >= 0, got {}", x));
  return {v[0], v[1], v[2]};
}

// A number for all three axes, or [x, y, z].
Eigen::Vector3d per_axis(const TomlSection& s, std::string_view key) {
  if (s.type_of(key) == "array") return non_negative_vec3(s, key);
  const double x = s.number(key);
  if (!std::isfinite(x) || x < 0) s.fail(key, fmt::format("uncertainties must be finite and >= 0, got {}", x));
  return Eigen::Vector3d::Constant(x);
}

std::string vec_text(const Eigen::Vector3d& v) { return fmt::format("[{:.6g}, {:.6g}, {:.6g}]", v(0), v(1), v(2)); }

}  // namespace

Eigen::Matrix<double, 9, 9> CageUncertainty::coil_matrix_covariance() const {
  Eigen::Matrix<double, 9, 9> cov = Eigen::Matrix<double, 9, 9>::Zero();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) cov(3 * r + c, 3 * r + c) = matrix_sigma_uT_per_A(r, c) * matrix_sigma_uT_per_A(r, c);
  return cov;
}

Eigen::Matrix3d CageUncertainty::ambient_covariance() const {
  return ambient_sigma_uT.cwiseProduct(ambient_sigma_uT).asDiagonal();
}

Eigen::Vector3d CageUncertainty::current_variance_A2(const Eigen::Vector3d& currents_A) const {
  const Eigen::Vector3d gain = current_gain_sigma_relative.cwiseProduct(currents_A);
  Eigen::Vector3d v = gain.cwiseProduct(gain) + current_offset_sigma_A.cwiseProduct(current_offset_sigma_A);
  for (int a = 0; a < 3; ++a)
    if (currents_A(a) < 0) v(a) += current_polarity_offset_sigma_A(a) * current_polarity_offset_sigma_A(a);
  return v;
}

Eigen::Matrix3d CageUncertainty::field_covariance_uT2(const Eigen::Matrix3d& coil_matrix_uT_per_A,
                                                      const Eigen::Vector3d& currents_A) const {
  Eigen::Matrix3d cov = ambient_covariance();
  // dB(k) = Σ_j dC(k, j)·I(j): independent elements, so row k collects Σ_j σ²(k, j)·I(j)².
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j) cov(k, k) += std::pow(matrix_sigma_uT_per_A(k, j) * currents_A(j), 2);
  cov += coil_matrix_uT_per_A * current_variance_A2(currents_A).asDiagonal() * coil_matrix_uT_per_A.transpose();
  return cov;
}

CageUncertainty parse_cage_uncertainty(const TomlSection& s, const Eigen::Matrix3d& coil_matrix_uT_per_A) {
  CageUncertainty u;
  u.where = s.where("source");
  const bool per_element = s.has("matrix_sigma_uT_per_A");
  const bool relative = s.has("matrix_relative_sigma");
  if (per_element == relative)
    s.fail(relative ? "matrix_relative_sigma" : "matrix_sigma_uT_per_A",
           "give either matrix_sigma_uT_per_A = [[xx, xy, xz], [yx, yy, yz], [zx, zy, zz]] (µT/A, 1σ per element) "
           "or matrix_relative_sigma = r or [rx, ry, rz] (relative, 1σ per coil axis)");
  if (per_element) {
    const auto rows = s.vec3_list("matrix_sigma_uT_per_A");
    if (rows.size() != 3)
      s.fail("matrix_sigma_uT_per_A",
             fmt::format("must be 3 rows [[xx, xy, xz], [yx, yy, yz], [zx, zy, zz]], got {}", rows.size()));
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        const double x = rows[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
        if (!std::isfinite(x) || x < 0)
          s.fail("matrix_sigma_uT_per_A", fmt::format("uncertainties must be finite and >= 0, got {}", x));
        u.matrix_sigma_uT_per_A(r, c) = x;
      }
  } else {
    const Eigen::Vector3d r = per_axis(s, "matrix_relative_sigma");
    if (r.maxCoeff() >= 0.5)
      s.fail("matrix_relative_sigma",
             fmt::format("{} is a relative figure (0.0005 = 0.05 %), not a percentage", r.maxCoeff()));
    u.matrix_relative_sigma = r;
    for (int j = 0; j < 3; ++j) u.matrix_sigma_uT_per_A.col(j).setConstant(r(j) * coil_matrix_uT_per_A.col(j).norm());
  }
  u.ambient_sigma_uT = non_negative_vec3(s, "ambient_sigma_uT");
  if (s.has("current_gain_sigma_relative")) {
    u.current_gain_sigma_relative = per_axis(s, "current_gain_sigma_relative");
    if (u.current_gain_sigma_relative.maxCoeff() >= 0.5)
      s.fail("current_gain_sigma_relative", fmt::format("{} is a relative figure (0.005 = 0.5 %), not a percentage",
                                                        u.current_gain_sigma_relative.maxCoeff()));
  }
  if (s.has("current_offset_sigma_A")) u.current_offset_sigma_A = per_axis(s, "current_offset_sigma_A");
  if (s.has("current_polarity_offset_sigma_A"))
    u.current_polarity_offset_sigma_A = per_axis(s, "current_polarity_offset_sigma_A");
  u.source = s.string("source");
  if (u.source.find_first_not_of(" \t") == std::string::npos)
    s.fail("source", "must say what the statement rests on (a characterisation run, a certificate)");
  s.reject_unknown();
  return u;
}

std::string cage_uncertainty_toml(const CageUncertainty& u, const std::string& comment) {
  std::ostringstream out;
  out << "[uncertainty]\n";
  std::istringstream lines(comment);
  for (std::string line; std::getline(lines, line);) out << "# " << line << "\n";
  out << "matrix_sigma_uT_per_A = [\n";
  for (int r = 0; r < 3; ++r)
    out << fmt::format("  [{:.6g}, {:.6g}, {:.6g}]{}\n", u.matrix_sigma_uT_per_A(r, 0), u.matrix_sigma_uT_per_A(r, 1),
                       u.matrix_sigma_uT_per_A(r, 2), r < 2 ? "," : "");
  out << "]\n";
  out << "ambient_sigma_uT = " << vec_text(u.ambient_sigma_uT) << "\n";
  out << "current_gain_sigma_relative = " << vec_text(u.current_gain_sigma_relative) << "\n";
  out << "current_offset_sigma_A = " << vec_text(u.current_offset_sigma_A) << "\n";
  out << "current_polarity_offset_sigma_A = " << vec_text(u.current_polarity_offset_sigma_A) << "\n";
  std::string source;
  for (const char c : u.source) {
    if (c == '"' || c == '\\') source += '\\';
    source += c == '\n' ? ' ' : c;
  }
  out << "source = \"" << source << "\"\n";
  return out.str();
}

}  // namespace hh::cage
