// SPDX-License-Identifier: MIT
#include "calib/vector_fit.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>

#include "calib/central_difference.hpp"
#include "calib/errors.hpp"
#include "calib/numeric_format.hpp"
#include "calib/outer_product.hpp"

namespace hh::calib {

void polar_decompose(const Eigen::Matrix3d& K, Eigen::Matrix3d& R, Eigen::Matrix3d& S) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(K, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU();
  const Eigen::Matrix3d V = svd.matrixV();
  Eigen::Vector3d s = svd.singularValues();
  if ((U * V.transpose()).determinant() < 0) {  // a reflection: fold it into the smallest singular value
    U.col(2) *= -1;
    s[2] *= -1;
  }
  R = U * V.transpose();
  S = V * s.asDiagonal() * V.transpose();
}

Eigen::Matrix3d best_rotation(const Samples& a, const Samples& b) {
  const Eigen::Matrix3d h = b * a.transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) d(2, 2) = -1;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

namespace {

Eigen::Vector3d rotation_vector_of(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.axis() * aa.angle();
}

}  // namespace

void complete_vector_calibration(VectorCalibration& v, const Eigen::Matrix<double, 12, 12>& cov) {
  const Eigen::Matrix<double, 12, 1> sd = cov.diagonal().cwiseSqrt();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) v.sigma_K(r, c) = sd[3 * r + c];
  v.sigma_b = sd.tail<3>();
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(v.K);
  if (!lu.isInvertible())
    throw CalibrationRefused("the fitted K is singular: the sensor does not respond on an axis");
  v.Kc = lu.inverse();
  v.bc = -v.Kc * v.b;
  polar_decompose(v.K, v.rotation, v.scale);
  v.rotation_vector = rotation_vector_of(v.rotation);
  v.rotation_angle_deg = v.rotation_vector.norm() * 180.0 / std::numbers::pi;
  // First-order propagation to Kc, bc and the rotation vector (central differences of the exact maps).
  auto outputs = [](const Eigen::Matrix<double, 12, 1>& theta) {
    Eigen::Matrix3d K;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) K(r, c) = theta[3 * r + c];
    const Eigen::Vector3d b = theta.tail<3>();
    const Eigen::Matrix3d Kc = K.inverse();
    Eigen::Matrix3d R, S;
    polar_decompose(K, R, S);
    Eigen::Matrix<double, 15, 1> o;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) o[3 * r + c] = Kc(r, c);
    o.segment<3>(9) = -Kc * b;
    o.segment<3>(12) = rotation_vector_of(R);
    return o;
  };
  Eigen::Matrix<double, 12, 1> theta;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) theta[3 * r + c] = v.K(r, c);
  theta.tail<3>() = v.b;
  const Eigen::MatrixXd G = central_jacobian(outputs, theta, 1e-7, 1e-2);
  const Eigen::VectorXd so = (G * cov * G.transpose()).diagonal().cwiseMax(0.0).cwiseSqrt();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) v.sigma_Kc(r, c) = so[3 * r + c];
  v.sigma_bc = so.segment<3>(9);
  v.sigma_rotation_vector_deg = so.segment<3>(12) * 180.0 / std::numbers::pi;
}

VectorCalibration fit_vector(const Samples& raw, const Samples& commanded) {
  if (raw.cols() != commanded.cols()) throw std::invalid_argument("raw and commanded sample counts differ");
  const Eigen::Index n = raw.cols();
  if (n < 5) throw CalibrationRefused("the vector fit has 4 parameters per axis and needs at least 5 samples");
  if (!raw.allFinite() || !commanded.allFinite())
    throw CalibrationRefused("the vector fit got a non-finite raw or commanded value");

  // Design [Bx By Bz 1], centred on the mean commanded field so that XᵀX is well conditioned.
  const Eigen::Vector3d B_mean = commanded.rowwise().mean();
  Eigen::Matrix4d xtx = Eigen::Matrix4d::Zero();
  Eigen::Matrix<double, 4, 3> xty = Eigen::Matrix<double, 4, 3>::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::Vector4d x;
    x << commanded.col(i) - B_mean, 1.0;
    add_outer_upper<4>(xtx, x);
    xty += x * raw.col(i).transpose();
  }
  xtx = symmetric_from_upper<4>(xtx);
  const Eigen::LDLT<Eigen::Matrix4d> ldlt(xtx);
  const Eigen::Matrix3d spread = xtx.topLeftCorner<3, 3>() / static_cast<double>(n);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> spread_eig(spread, Eigen::EigenvaluesOnly);
  if (ldlt.info() != Eigen::Success || !(spread_eig.eigenvalues()[0] > 1e-6 * spread_eig.eigenvalues()[2]))
    throw CalibrationRefused("the commanded fields do not span three dimensions (spread " +
                             fmt_vec(spread_eig.eigenvalues().cwiseSqrt(), 3) +
                             " µT): the vector fit is not determined");
  const Eigen::Matrix<double, 4, 3> coef = ldlt.solve(xty);  // column j: (K_j0, K_j1, K_j2, c_j) for raw axis j
  const Eigen::Matrix4d xtx_inv = ldlt.solve(Eigen::Matrix4d::Identity());

  VectorCalibration v;
  v.n_samples = v.n_used = static_cast<std::size_t>(n);
  v.K = coef.topRows<3>().transpose();
  v.b = coef.row(3).transpose() - v.K * B_mean;

  // Residual variance per raw axis; the three axes are independent regressions on the same design.
  Eigen::Vector3d rss = Eigen::Vector3d::Zero();
  for (Eigen::Index i = 0; i < n; ++i) rss += (raw.col(i) - v.K * commanded.col(i) - v.b).cwiseAbs2();
  const Eigen::Vector3d s2 = rss / static_cast<double>(n - 4);
  v.residual_rms_uT = (rss / static_cast<double>(n)).cwiseSqrt();

  // Covariance of θ = (K row-major 9, b 3). For axis j, (K_j·, c_j) has covariance s2_j (XᵀX)⁻¹, and
  // b_j = c_j − K_j·B_mean.
  Eigen::Matrix<double, 12, 12> cov = Eigen::Matrix<double, 12, 12>::Zero();
  for (int j = 0; j < 3; ++j) {
    Eigen::Matrix4d t = Eigen::Matrix4d::Identity();  // (K_j0..2, b_j) = t · (K_j0..2, c_j)
    t.block<1, 3>(3, 0) = -B_mean.transpose();
    const Eigen::Matrix4d c = s2[j] * t * xtx_inv * t.transpose();
    cov.block<3, 3>(3 * j, 3 * j) = c.topLeftCorner<3, 3>();
    cov.block<3, 1>(3 * j, 9 + j) = c.block<3, 1>(0, 3);
    cov.block<1, 3>(9 + j, 3 * j) = c.block<1, 3>(3, 0);
    cov(9 + j, 9 + j) = c(3, 3);
  }
  complete_vector_calibration(v, cov);

  double sum = 0;
  for (Eigen::Index i = 0; i < n; ++i) sum += (v.Kc * raw.col(i) + v.bc - commanded.col(i)).squaredNorm();
  v.vector_residual_rms_uT = std::sqrt(sum / static_cast<double>(n));
  return v;
}

}  // namespace hh::calib
