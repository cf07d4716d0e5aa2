// SPDX-License-Identifier: MIT
#include "calib/joint_outputs.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/LU>

#include "calib/vector_fit.hpp"

namespace hh::calib {
namespace {

constexpr double kArcsecPerRad = 180.0 * 3600.0 / std::numbers::pi;
constexpr std::array<std::array<int, 2>, 3> kPairs = {{{0, 1}, {0, 2}, {1, 2}}};

double angle_less_right(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double c = a.dot(b) / (a.norm() * b.norm());
  return std::acos(std::clamp(c, -1.0, 1.0)) - std::numbers::pi / 2;
}

}  // namespace

SensorIntrinsics sensor_intrinsics(const Eigen::Matrix3d& K, const Eigen::Vector3d& b_uT) {
  SensorIntrinsics out;
  for (int i = 0; i < 3; ++i) out.scale_error_ppm(i) = 1e6 * (K.row(i).norm() - 1);
  for (std::size_t q = 0; q < 3; ++q)
    out.nonorthogonality_arcsec(static_cast<Eigen::Index>(q)) =
        kArcsecPerRad * angle_less_right(K.row(kPairs[q][0]).transpose(), K.row(kPairs[q][1]).transpose());
  out.offset_nT = 1e3 * b_uT;
  return out;
}

Eigen::Matrix<double, 9, 1> intrinsic_vector(const SensorIntrinsics& i) {
  Eigen::Matrix<double, 9, 1> v;
  v << i.scale_error_ppm, i.nonorthogonality_arcsec, i.offset_nT;
  return v;
}

CoilShape coil_shape(const Eigen::Matrix3d& C) {
  CoilShape out;
  for (int j = 0; j < 3; ++j) out.coil_constant_uT_per_A(j) = C.col(j).norm();
  for (std::size_t q = 0; q < 3; ++q)
    out.orthogonality_arcsec(static_cast<Eigen::Index>(q)) =
        kArcsecPerRad * angle_less_right(C.col(kPairs[q][0]), C.col(kPairs[q][1]));
  return out;
}

namespace joint {

Eigen::Matrix3d orientation_of(const Eigen::Matrix3d& C_gauge, const Eigen::Matrix3d& configured) {
  return best_rotation(C_gauge, configured);
}

Eigen::Vector3d small_rotation(const Eigen::Matrix3d& E) {
  return {(E(2, 1) - E(1, 2)) / 2, (E(0, 2) - E(2, 0)) / 2, (E(1, 0) - E(0, 1)) / 2};
}

Eigen::VectorXd outputs(const Layout& layout, const Eigen::VectorXd& theta, const OutputContext& ctx) {
  const auto n_sensors = static_cast<int>(layout.sensors.size());
  Eigen::VectorXd out = Eigen::VectorXd::Zero(kCageOutputs + kSensorOutputs * n_sensors);
  const Eigen::Matrix3d Cg = coil_matrix_of(theta);
  const Eigen::Matrix3d Q = orientation_of(Cg, ctx.configured);
  const Eigen::Matrix3d C = Q * Cg;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(3 * r + c) = C(r, c);
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  for (int d = 0; d <= layout.degree; ++d) a += ctx.legendre_middle(d) * theta.segment<3>(layout.ambient + 3 * d);
  out.segment<3>(9) = Q * a;
  const CoilShape shape = coil_shape(Cg);
  out.segment<3>(kShapeAt) = shape.coil_constant_uT_per_A;
  out.segment<3>(kShapeAt + 3) = shape.orthogonality_arcsec;
  for (std::size_t k = 0; k < 3; ++k)
    for (std::size_t s = 0; s < 2; ++s)
      if (layout.offset[k][s] >= 0)
        out(kOffsetAt + static_cast<Eigen::Index>(2 * k + s)) = theta(layout.offset[k][s]);
  for (int s = 0; s < n_sensors; ++s) {
    const SensorLayout& sl = layout.sensors[static_cast<std::size_t>(s)];
    Eigen::Matrix3d Kg;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) Kg(r, c) = theta(sl.base + 3 * r + c);
    const Eigen::Vector3d b = theta.segment<3>(sl.base + 9);
    const Eigen::Matrix3d K = Kg * Q.transpose();
    const Eigen::Matrix3d Kc = K.inverse();
    const Eigen::Index at = kCageOutputs + kSensorOutputs * s;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) out(at + 3 * r + c) = Kc(r, c);
    out.segment<3>(at + 9) = -Kc * b;
    out.segment<9>(at + kIntrinsicAt) = intrinsic_vector(sensor_intrinsics(Kg, b));
    Eigen::Matrix3d R, S;
    polar_decompose(K, R, S);
    const Eigen::Matrix3d& R0 =
        static_cast<std::size_t>(s) < ctx.rotation_at.size() ? ctx.rotation_at[std::size_t(s)] : R;
    out.segment<3>(at + kRotationAt) = small_rotation(R0.transpose() * R) * 180.0 / std::numbers::pi;
  }
  return out;
}

Eigen::MatrixXd outputs_jacobian(const Layout& layout, const Eigen::VectorXd& theta, const OutputContext& ctx) {
  const Eigen::VectorXd f0 = outputs(layout, theta, ctx);
  Eigen::MatrixXd J(f0.size(), theta.size());
  for (Eigen::Index k = 0; k < theta.size(); ++k) {
    const double h = 1e-7 * std::max(std::abs(theta(k)), k < layout.cage_size && k < 6 ? 1.0 : 1e-3);
    Eigen::VectorXd up = theta, down = theta;
    up(k) += h;
    down(k) -= h;
    J.col(k) = (outputs(layout, up, ctx) - outputs(layout, down, ctx)) / (2 * h);
  }
  return J;
}

Eigen::MatrixXd orientation_jacobian(const Layout& layout, const Eigen::VectorXd& theta, const OutputContext& ctx) {
  const Eigen::VectorXd f0 = outputs(layout, theta, ctx);
  Eigen::MatrixXd J(f0.size(), 9);
  for (int k = 0; k < 9; ++k) {
    OutputContext up = ctx, down = ctx;
    const double h = 1e-6 * std::max(1.0, std::abs(ctx.configured(k / 3, k % 3)));
    up.configured(k / 3, k % 3) += h;
    down.configured(k / 3, k % 3) -= h;
    J.col(k) = (outputs(layout, theta, up) - outputs(layout, theta, down)) / (2 * h);
  }
  // The gauge-invariant outputs do not depend on the orientation: exactly zero, not a difference's rounding.
  J.middleRows(kShapeAt, 12).setZero();
  for (std::size_t s = 0; s < layout.sensors.size(); ++s)
    J.middleRows(kCageOutputs + kSensorOutputs * static_cast<Eigen::Index>(s) + kIntrinsicAt, 9).setZero();
  return J;
}

Eigen::Matrix<double, 3, 9> orientation_rotation_jacobian(const Eigen::Matrix3d& Cg,
                                                          const Eigen::Matrix3d& configured) {
  const Eigen::Matrix3d Q0 = orientation_of(Cg, configured);
  Eigen::Matrix<double, 3, 9> J;
  for (int k = 0; k < 9; ++k) {
    Eigen::Matrix3d up = configured, down = configured;
    const double h = 1e-6 * std::max(1.0, std::abs(configured(k / 3, k % 3)));
    up(k / 3, k % 3) += h;
    down(k / 3, k % 3) -= h;
    J.col(k) = (small_rotation(orientation_of(Cg, up) * Q0.transpose()) -
                small_rotation(orientation_of(Cg, down) * Q0.transpose())) /
               (2 * h);
  }
  return J;
}

}  // namespace joint
}  // namespace hh::calib
