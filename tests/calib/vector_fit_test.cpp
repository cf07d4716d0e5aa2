// SPDX-License-Identifier: MIT
#include "calib/vector_fit.hpp"

#include <cmath>

#include <Eigen/LU>
#include <catch2/catch.hpp>

#include "synthetic.hpp"

using namespace hh::calib;
using namespace hh::calib::test;

namespace {
// Commanded fields: a sphere sweep at 50 µT plus magnitude steps along a diagonal.
Samples commanded_fields(int n) {
  Samples B(3, n + 5);
  B.leftCols(n) = 50.0 * fibonacci_directions(n);
  for (int k = 0; k < 5; ++k) B.col(n + k) = (10.0 + 20.0 * k) * Eigen::Vector3d(1, 1, 1).normalized();
  return B;
}

}  // namespace

TEST_CASE("vector fit: exact data give K, b, Kc = K⁻¹ and the mounting rotation exactly", "[calib][vector]") {
  const Samples B = commanded_fields(200);
  const Eigen::Matrix3d K = mounted_K();
  const Eigen::Vector3d b(3.0, -2.0, 1.0);
  const Samples raw = (K * B).colwise() + b;
  const VectorCalibration v = fit_vector(raw, B);
  CHECK((v.K - K).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((v.b - b).cwiseAbs().maxCoeff() < 1e-10);
  CHECK((v.Kc * K - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-12);
  CHECK(v.rotation.determinant() == Approx(1.0).epsilon(1e-14));
  CHECK((v.rotation * v.scale - K).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((v.scale - v.scale.transpose()).cwiseAbs().maxCoeff() < 1e-14);
  CHECK(v.vector_residual_rms_uT < 1e-10);
}

TEST_CASE("polar decomposition of soft·R returns R when the soft part is symmetric", "[calib][vector]") {
  Eigen::Matrix3d S;
  S << 1.05, 0.02, 0.01, 0.02, 0.95, 0.0, 0.01, 0.0, 1.0;
  const Eigen::Matrix3d R = rotation(Eigen::Vector3d(0, 0, 1), 30.0);
  Eigen::Matrix3d R_out, S_out;
  polar_decompose(R * S, R_out, S_out);  // K = R·S with S symmetric: exactly recoverable
  CHECK((R_out - R).cwiseAbs().maxCoeff() < 1e-13);
  CHECK((S_out - S).cwiseAbs().maxCoeff() < 1e-13);
}

TEST_CASE("best_rotation recovers a known rotation between point sets", "[calib][vector]") {
  const Samples a = 50.0 * uniform_directions(50, 3);
  const Eigen::Matrix3d R = rotation(Eigen::Vector3d(2, 1, -1), 17.0);
  const Samples b = R * a;
  CHECK((best_rotation(a, b) - R).cwiseAbs().maxCoeff() < 1e-13);
}

TEST_CASE("vector fit sigmas match the Monte-Carlo scatter", "[calib][vector][uncertainty]") {
  const Samples B = commanded_fields(300);
  const Eigen::Matrix3d K = mounted_K();
  const Eigen::Vector3d b(3.0, -2.0, 1.0);
  const double sigma = 0.05;
  const int runs = 300;
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g(0, sigma);
  std::vector<VectorCalibration> fits;
  for (int k = 0; k < runs; ++k) {
    Samples raw = (K * B).colwise() + b;
    for (Eigen::Index i = 0; i < raw.size(); ++i) raw.data()[i] += g(rng);
    fits.push_back(fit_vector(raw, B));
  }
  double m_b0 = 0, m_k01 = 0, m_rot = 0, s_b0 = 0, s_k01 = 0, s_rot = 0;
  for (const auto& f : fits) {
    m_b0 += f.bc[0] / runs;
    m_k01 += f.Kc(0, 1) / runs;
    m_rot += f.rotation_vector[2] / runs;
  }
  double rep_b0 = 0, rep_k01 = 0, rep_rot = 0;
  for (const auto& f : fits) {
    s_b0 += std::pow(f.bc[0] - m_b0, 2) / (runs - 1);
    s_k01 += std::pow(f.Kc(0, 1) - m_k01, 2) / (runs - 1);
    s_rot += std::pow(f.rotation_vector[2] - m_rot, 2) / (runs - 1);
    rep_b0 += f.sigma_bc[0] / runs;
    rep_k01 += f.sigma_Kc(0, 1) / runs;
    rep_rot += f.sigma_rotation_vector_deg[2] * M_PI / 180 / runs;
  }
  CHECK(rep_b0 == Approx(std::sqrt(s_b0)).epsilon(0.15));
  CHECK(rep_k01 == Approx(std::sqrt(s_k01)).epsilon(0.15));
  CHECK(rep_rot == Approx(std::sqrt(s_rot)).epsilon(0.15));
  // Unbiased to the noise: the mean rotation angle is the true 5°.
  double angle = 0;
  for (const auto& f : fits) angle += f.rotation_angle_deg / runs;
  CHECK(angle == Approx(5.0).margin(5 * rep_rot * 180 / M_PI / std::sqrt(runs) + 1e-3));
}

TEST_CASE("vector fit refuses commanded fields that do not span 3-D", "[calib][vector]") {
  Samples B(3, 20);
  for (int i = 0; i < 20; ++i) B.col(i) << 50 * std::cos(i * 0.3), 50 * std::sin(i * 0.3), 0.0;
  const Samples raw = B;
  CHECK_THROWS_WITH(fit_vector(raw, B), Catch::Matchers::Contains("three dimensions"));
}
