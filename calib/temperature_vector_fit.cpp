// SPDX-License-Identifier: MIT
#include "calib/temperature_vector_fit.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "calib/errors.hpp"
#include "calib/numeric_format.hpp"
#include "calib/outer_product.hpp"

namespace hh::calib {

TemperatureCalibration fit_vector_with_temperature(const Samples& raw, const Samples& reference,
                                                   const Eigen::VectorXd& temperature_C,
                                                   std::optional<double> reference_temperature_C) {
  const Eigen::Index n = raw.cols();
  if (reference.cols() != n || temperature_C.size() != n)
    throw std::invalid_argument("raw, reference and temperature sample counts differ");
  if (n < 9)
    throw CalibrationRefused("the temperature vector fit has 8 parameters per axis and needs at least 9 samples");
  if (!raw.allFinite() || !reference.allFinite() || !temperature_C.allFinite())
    throw CalibrationRefused("the temperature vector fit got a non-finite raw, reference or temperature value");

  TemperatureCalibration t;
  t.n_samples = t.n_used = static_cast<std::size_t>(n);
  const double mean_T = temperature_C.mean();
  t.reference_temperature_C = reference_temperature_C.value_or(mean_T);
  t.temperature_spread_C = std::sqrt((temperature_C.array() - mean_T).square().mean());
  if (!(t.temperature_spread_C >= kMinTemperatureSpreadC))
    throw CalibrationRefused("the temperature spread " + fmt_g(t.temperature_spread_C, 3) +
                             " °C (standard deviation) does not determine the temperature terms: at least " +
                             fmt_g(kMinTemperatureSpreadC, 2) + " °C is needed");

  // Design [raw − m, 1, ΔT·(raw − m), ΔT], columns scaled to unit RMS so that the normal matrix is well
  // conditioned whatever the units.
  const Eigen::Vector3d m = raw.rowwise().mean();
  using Row = Eigen::Matrix<double, 8, 1>;
  auto row_of = [&](Eigen::Index i) {
    const Eigen::Vector3d d = raw.col(i) - m;
    const double dT = temperature_C[i] - t.reference_temperature_C;
    Row x;
    x << d, 1.0, dT * d, dT;
    return x;
  };
  Row rms = Row::Zero();
  for (Eigen::Index i = 0; i < n; ++i) rms += row_of(i).cwiseAbs2();
  rms = (rms / static_cast<double>(n)).cwiseSqrt().cwiseMax(1e-300);
  const Row inv_rms = rms.cwiseInverse();
  Eigen::Matrix<double, 8, 8> xtx = Eigen::Matrix<double, 8, 8>::Zero();
  Eigen::Matrix<double, 8, 3> xty = Eigen::Matrix<double, 8, 3>::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Row x = row_of(i).cwiseProduct(inv_rms);
    add_outer_upper<8>(xtx, x);
    xty += x * reference.col(i).transpose();
  }
  xtx = symmetric_from_upper<8>(xtx);
  const Eigen::LDLT<Eigen::Matrix<double, 8, 8>> ldlt(xtx);
  if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-10))
    throw CalibrationRefused("the samples do not determine the temperature terms (reciprocal condition " +
                             fmt_g(ldlt.rcond(), 3) +
                             "): the reference fields do not span three dimensions at each temperature, or the "
                             "temperature follows the field");
  const Eigen::Matrix<double, 8, 3> coef = inv_rms.asDiagonal() * ldlt.solve(xty);  // column j: output axis j
  const Eigen::Matrix<double, 8, 8> cov_unit =
      inv_rms.asDiagonal() * ldlt.solve(Eigen::Matrix<double, 8, 8>::Identity()) * inv_rms.asDiagonal();

  t.Kc = coef.topRows<3>().transpose();
  t.Kc_per_C = coef.middleRows<3>(4).transpose();
  t.bc = coef.row(3).transpose() - t.Kc * m;
  t.bc_per_C = coef.row(7).transpose() - t.Kc_per_C * m;

  Eigen::Vector3d rss = Eigen::Vector3d::Zero();
  double sum = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double dT = temperature_C[i] - t.reference_temperature_C;
    const Eigen::Vector3d h = (t.Kc + dT * t.Kc_per_C) * raw.col(i) + t.bc + dT * t.bc_per_C;
    rss += (h - reference.col(i)).cwiseAbs2();
    sum += (h - reference.col(i)).squaredNorm();
  }
  t.vector_residual_rms_uT = std::sqrt(sum / static_cast<double>(n));
  const Eigen::Vector3d s2 = rss / static_cast<double>(n - 8);

  // bc = c − Kc·m and bc_per_C = d − Kc_per_C·m are linear in the coefficients: one transform per axis.
  Eigen::Matrix<double, 8, 8> T = Eigen::Matrix<double, 8, 8>::Identity();
  T.block<1, 3>(3, 0) = -m.transpose();
  T.block<1, 3>(7, 4) = -m.transpose();
  const Eigen::Matrix<double, 8, 8> cov_out = T * cov_unit * T.transpose();
  for (int j = 0; j < 3; ++j) {
    const Eigen::Matrix<double, 8, 1> sd = (s2[j] * cov_out.diagonal()).cwiseMax(0.0).cwiseSqrt();
    t.sigma_Kc.row(j) = sd.head<3>().transpose();
    t.sigma_bc[j] = sd[3];
    t.sigma_Kc_per_C.row(j) = sd.segment<3>(4).transpose();
    t.sigma_bc_per_C[j] = sd[7];
  }
  return t;
}

}  // namespace hh::calib
