// SPDX-License-Identifier: MIT
#include "metrology/parameters.hpp"

#include <numbers>

#include <Eigen/LU>

namespace hh::metrology {

Vector12d pack(const FitParams& p) {
  Vector12d v;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) v[kc_index(r, c)] = p.Kc(r, c);
  v.tail<3>() = p.bc;
  return v;
}

FitParams unpack(const Vector12d& v) {
  FitParams p;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) p.Kc(r, c) = v[kc_index(r, c)];
  p.bc = v.tail<3>();
  return p;
}

SourceFigures figures_of(const Matrix12d& covariance, const FitParams& at) {
  constexpr double kArcsecPerRad = 180.0 / std::numbers::pi * 3600.0;
  SourceFigures f;
  for (int a = 0; a < 3; ++a) {
    f.offset_nT[a] = std::sqrt(std::max(covariance(bc_index(a), bc_index(a)), 0.0)) * 1e3;
    const double kc = std::abs(at.Kc(a, a));
    const double s = std::sqrt(std::max(covariance(kc_index(a, a), kc_index(a, a)), 0.0));
    f.scale_ppm[a] = kc > 0 ? s / kc * 1e6 : 0.0;
  }
  // E = δKc·M with M = Kc⁻¹ is linear in δKc: E_ij = Σ_k δKc_ik M_kj. ω = A·vec(δKc) with A (3 x 9).
  const Eigen::Matrix3d M = at.Kc.inverse();
  auto e_row = [&M](int i, int j) {
    Eigen::Matrix<double, 1, 9> row = Eigen::Matrix<double, 1, 9>::Zero();
    for (int k = 0; k < 3; ++k) row[kc_index(i, k)] = M(k, j);
    return row;
  };
  Eigen::Matrix<double, 3, 9> A;
  A.row(0) = (e_row(2, 1) - e_row(1, 2)) / 2;
  A.row(1) = (e_row(0, 2) - e_row(2, 0)) / 2;
  A.row(2) = (e_row(1, 0) - e_row(0, 1)) / 2;
  const Eigen::Matrix3d cov_omega = A * covariance.topLeftCorner<9, 9>() * A.transpose();
  f.angle_arcsec = std::sqrt(std::max(cov_omega.trace(), 0.0)) * kArcsecPerRad;
  return f;
}

FigureVariances figure_variances(const SourceFigures& f) {
  FigureVariances v;
  v << f.offset_nT.cwiseAbs2(), f.scale_ppm.cwiseAbs2(), f.angle_arcsec * f.angle_arcsec;
  return v;
}

FigureVariances variance_shares(const SourceFigures& line, const SourceFigures& total) {
  const FigureVariances l = figure_variances(line), t = figure_variances(total);
  FigureVariances s;
  for (Eigen::Index k = 0; k < s.size(); ++k) s(k) = t(k) > 0 ? l(k) / t(k) : 0.0;
  return s;
}

Eigen::Matrix3d sigma_Kc_of(const Matrix12d& covariance) {
  Eigen::Matrix3d s;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) s(r, c) = std::sqrt(std::max(covariance(kc_index(r, c), kc_index(r, c)), 0.0));
  return s;
}

Eigen::Vector3d sigma_bc_of(const Matrix12d& covariance) {
  Eigen::Vector3d s;
  for (int a = 0; a < 3; ++a) s[a] = std::sqrt(std::max(covariance(bc_index(a), bc_index(a)), 0.0));
  return s;
}

}  // namespace hh::metrology
