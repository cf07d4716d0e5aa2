// SPDX-License-Identifier: MIT
#include "metrology/parameters.hpp"

#include <numbers>

#include <Eigen/Geometry>
#include <catch2/catch.hpp>

using namespace hh::metrology;

TEST_CASE("pack and unpack are inverse, Kc row-major then bc") {
  FitParams p;
  p.Kc << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  p.bc << 10, 11, 12;
  const Vector12d v = pack(p);
  CHECK(v[kc_index(1, 2)] == 6);
  CHECK(v[bc_index(2)] == 12);
  const FitParams q = unpack(v);
  CHECK(q.Kc == p.Kc);
  CHECK(q.bc == p.bc);
}

TEST_CASE("figures: offsets in nT, diagonal scales in ppm of their value") {
  FitParams at;
  at.Kc = Eigen::Vector3d(2.0, 1.0, 0.5).asDiagonal();
  Matrix12d cov = Matrix12d::Zero();
  cov(bc_index(0), bc_index(0)) = 0.004 * 0.004;          // 4 nT
  cov(kc_index(0, 0), kc_index(0, 0)) = (2e-4) * (2e-4);  // 2e-4 of 2 = 100 ppm
  cov(kc_index(2, 2), kc_index(2, 2)) = (1e-5) * (1e-5);  // 1e-5 of 0.5 = 20 ppm
  const SourceFigures f = figures_of(cov, at);
  CHECK(f.offset_nT[0] == Approx(4.0));
  CHECK(f.offset_nT[1] == 0.0);
  CHECK(f.scale_ppm[0] == Approx(100.0));
  CHECK(f.scale_ppm[2] == Approx(20.0));
  CHECK(f.angle_arcsec == 0.0);
}

TEST_CASE("figures: a pure small rotation of the calibrated frame shows as its angle") {
  // δKc = [ω]× Kc with ω ~ N(0, s²) about z only: the RMS rotation is s.
  FitParams at;
  at.Kc << 1.02, 0.01, 0, -0.02, 0.97, 0.003, 0.0, 0.01, 1.01;
  const double s = 1e-5;  // rad
  Eigen::Matrix3d omega_z;
  omega_z << 0, -1, 0, 1, 0, 0, 0, 0, 0;
  const Eigen::Matrix3d d = omega_z * at.Kc;  // δKc per unit ω_z
  Eigen::Matrix<double, 12, 1> j = Eigen::Matrix<double, 12, 1>::Zero();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) j[kc_index(r, c)] = d(r, c);
  const Matrix12d cov = j * j.transpose() * s * s;
  const SourceFigures f = figures_of(cov, at);
  CHECK(f.angle_arcsec == Approx(s * 180 / std::numbers::pi * 3600).epsilon(1e-9));
  // A pure scale error has no rotation.
  Eigen::Matrix<double, 12, 1> k = Eigen::Matrix<double, 12, 1>::Zero();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) k[kc_index(r, c)] = at.Kc(r, c);
  CHECK(figures_of(k * k.transpose() * 1e-8, at).angle_arcsec == Approx(0.0).margin(1e-9));
}

TEST_CASE("sigma of Kc and bc from a covariance") {
  Matrix12d cov = Matrix12d::Zero();
  cov(kc_index(0, 1), kc_index(0, 1)) = 9e-8;
  cov(bc_index(1), bc_index(1)) = 4e-6;
  CHECK(sigma_Kc_of(cov)(0, 1) == Approx(3e-4));
  CHECK(sigma_Kc_of(cov)(1, 0) == 0.0);
  CHECK(sigma_bc_of(cov)[1] == Approx(2e-3));
}
