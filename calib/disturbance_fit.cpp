// SPDX-License-Identifier: MIT
#include "calib/disturbance_fit.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <Eigen/Cholesky>

#include "calib/chi_square.hpp"
#include "calib/errors.hpp"
#include "calib/numeric_format.hpp"

namespace hh::calib {
namespace {

// Reciprocal condition below which a column of the (unit-RMS scaled) design is taken as dependent on the
// ones before it.
constexpr double kMinRcond = 1e-11;

struct LeastSquares {
  Eigen::MatrixXd coef;     // P x 3
  Eigen::MatrixXd xtx_inv;  // P x P, of the unscaled design
  Eigen::Vector3d rss = Eigen::Vector3d::Zero();
};

// The columns scaled to unit RMS, so that one condition threshold serves any units.
Eigen::VectorXd column_scales(const Eigen::MatrixXd& X) {
  Eigen::VectorXd s(X.cols());
  for (Eigen::Index c = 0; c < X.cols(); ++c) {
    const double rms = std::sqrt(X.col(c).squaredNorm() / static_cast<double>(X.rows()));
    s[c] = rms > 0 ? 1.0 / rms : 0.0;
  }
  return s;
}

// The first column (0-based) that depends on the ones before it, or -1 when the design has full rank.
Eigen::Index first_dependent_column(const Eigen::MatrixXd& X) {
  const Eigen::VectorXd s = column_scales(X);
  const Eigen::MatrixXd xs = X * s.asDiagonal();
  const Eigen::MatrixXd xtx = xs.transpose() * xs;
  for (Eigen::Index k = 1; k <= X.cols(); ++k) {
    if (s[k - 1] == 0) return k - 1;
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(xtx.topLeftCorner(k, k));
    if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > kMinRcond)) return k - 1;
  }
  return -1;
}

LeastSquares solve(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y) {
  const Eigen::VectorXd s = column_scales(X);
  const Eigen::MatrixXd xs = X * s.asDiagonal();
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(xs.transpose() * xs);
  LeastSquares r;
  r.coef = s.asDiagonal() * ldlt.solve(xs.transpose() * Y);
  r.xtx_inv = s.asDiagonal() * ldlt.solve(Eigen::MatrixXd::Identity(X.cols(), X.cols())) * s.asDiagonal();
  r.rss = (Y - X * r.coef).colwise().squaredNorm().transpose();
  return r;
}

// Distinct values of a current to within `tolerance`.
int distinct_levels(const Eigen::VectorXd& current, double tolerance) {
  std::vector<double> v(current.data(), current.data() + current.size());
  std::sort(v.begin(), v.end());
  int levels = v.empty() ? 0 : 1;
  for (std::size_t k = 1; k < v.size(); ++k)
    if (v[k] - v[k - 1] > tolerance) ++levels;
  return levels;
}

void check_input(const Samples& raw, const Samples& reference, const DisturbanceInput& input) {
  if (raw.cols() != reference.cols() || input.current_A.cols() != raw.cols())
    throw std::invalid_argument("raw, reference and current sample counts differ");
  if (static_cast<std::size_t>(input.current_A.rows()) != input.names.size())
    throw std::invalid_argument("one name per disturbance channel");
  if (input.names.empty()) throw std::invalid_argument("no disturbance channel");
  if (!raw.allFinite() || !reference.allFinite() || !input.current_A.allFinite())
    throw CalibrationRefused("the disturbance fit got a non-finite raw, reference or current value");
  if (input.noise_sigma_uT && !(*input.noise_sigma_uT > 0))
    throw std::invalid_argument("the noise sigma must be positive");
}

// The fit shared by the joint and the given-calibration forms. `base` holds the columns before the
// channels' (B − B̄ and 1, or nothing), `target` the regressed values (raw, or raw − K·B − b).
struct Design {
  Eigen::MatrixXd base;                                      // N x P0
  Eigen::MatrixXd state;                                     // channels x N: remanence state
  std::vector<Eigen::Index> remanence;                       // channels whose rⱼ is fitted, in column order
  Eigen::Vector3d reference_mean = Eigen::Vector3d::Zero();  // B̄ of the joint form
};

DisturbanceFit fit_common(const Eigen::MatrixXd& target, Design d, const DisturbanceInput& input,
                          DisturbanceFit fit) {
  const Eigen::Index n = target.rows();
  const Eigen::Index J = input.current_A.rows();
  const Eigen::Index p0 = d.base.cols();
  const Eigen::VectorXd tol = zero_tolerances(input);
  d.state = remanence_state(input.current_A, tol);

  // The remanence columns that can be fitted: the channel was switched off after being on, and its state is
  // not a combination of the other columns (a single polarity with no sample before the first level: sⱼ is
  // then 1 on every off sample, indistinguishable from the intercept).
  auto design_with = [&](const std::vector<Eigen::Index>& rem) {
    Eigen::MatrixXd X(n, p0 + J + static_cast<Eigen::Index>(rem.size()));
    X.leftCols(p0) = d.base;
    X.middleCols(p0, J) = input.current_A.transpose();
    for (std::size_t k = 0; k < rem.size(); ++k)
      X.col(p0 + J + static_cast<Eigen::Index>(k)) = d.state.row(rem[k]).transpose();
    return X;
  };
  {
    const Eigen::Index bad = first_dependent_column(design_with({}));
    if (bad >= 0 && bad < p0)
      throw CalibrationRefused(
          "the reference fields do not span three dimensions: the fit with disturbances is not determined");
    if (bad >= 0) {
      const std::string& name = input.names[static_cast<std::size_t>(bad - p0)];
      throw CalibrationRefused(
          "the current of channel " + name +
          (input.current_A.row(bad - p0).cwiseAbs().maxCoeff() == 0
               ? std::string(" is zero in every sample")
               : std::string(" does not vary independently of the field and the other channels")) +
          ": its coupling is not determined");
    }
  }
  if (input.fit_remanence)
    for (Eigen::Index j = 0; j < J; ++j) {
      const std::string& name = input.names[static_cast<std::size_t>(j)];
      if (d.state.row(j).cwiseAbs().maxCoeff() == 0) {
        fit.warnings.push_back("channel " + name + ": never off after being on, its remanence is not fitted");
        continue;
      }
      std::vector<Eigen::Index> trial = d.remanence;
      trial.push_back(j);
      if (first_dependent_column(design_with(trial)) >= 0) {
        fit.warnings.push_back("channel " + name +
                               ": its off-state after being on does not vary independently of the other columns, "
                               "its remanence is not fitted");
        continue;
      }
      d.remanence = trial;
    }
  const Eigen::MatrixXd X = design_with(d.remanence);
  const Eigen::Index P = X.cols();
  if (n <= P + 1)
    throw CalibrationRefused("the fit with disturbances has " + std::to_string(P) +
                             " parameters per axis and needs more than " + std::to_string(P + 1) + " samples");
  const LeastSquares ls = solve(X, target);

  fit.n_samples = static_cast<std::size_t>(n);
  fit.residual_rms_uT = (ls.rss / static_cast<double>(n)).cwiseSqrt();
  const Eigen::Vector3d s2_fit = ls.rss / static_cast<double>(n - P);
  fit.noise_given = input.noise_sigma_uT.has_value();
  const Eigen::Vector3d s2 =
      fit.noise_given ? Eigen::Vector3d::Constant(*input.noise_sigma_uT * *input.noise_sigma_uT) : s2_fit;
  fit.noise_sigma_uT = std::sqrt(s2.mean());
  if (fit.noise_given) fit.chi2_p = chi_square_upper_tail(ls.rss.sum() / s2[0], 3.0 * static_cast<double>(n - P));

  auto block = [&](Eigen::Index col) {  // 3x3 covariance of the column's three axis coefficients
    Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
    for (int a = 0; a < 3; ++a) c(a, a) = s2[a] * ls.xtx_inv(col, col);
    return c;
  };
  for (Eigen::Index j = 0; j < J; ++j) {
    DisturbanceChannel ch;
    ch.name = input.names[static_cast<std::size_t>(j)];
    ch.coupling_uT_per_A = ls.coef.row(p0 + j).transpose();
    ch.covariance_coupling = block(p0 + j);
    ch.sigma_coupling_uT_per_A = ch.covariance_coupling.diagonal().cwiseSqrt();
    ch.max_current_A = input.current_A.row(j).cwiseAbs().maxCoeff();
    ch.zero_tolerance_A = tol[j];
    ch.field_at_max_uT = ch.coupling_uT_per_A * ch.max_current_A;
    const auto it = std::find(d.remanence.begin(), d.remanence.end(), j);
    if (it != d.remanence.end()) {
      const Eigen::Index col = p0 + J + (it - d.remanence.begin());
      ch.remanence_uT = ls.coef.row(col).transpose();
      ch.covariance_remanence = block(col);
      ch.sigma_remanence_uT = ch.covariance_remanence.diagonal().cwiseSqrt();
    }
    // Linearity: iⱼ² and iⱼ³ added (scaled to the channel's largest current, for the conditioning).
    if (distinct_levels(input.current_A.row(j).transpose(), tol[j]) >= 4) {
      Eigen::MatrixXd Xe(n, P + 2);
      Xe.leftCols(P) = X;
      const Eigen::ArrayXd u = input.current_A.row(j).transpose().array() / ch.max_current_A;
      Xe.col(P) = u.square().matrix();
      Xe.col(P + 1) = u.cube().matrix();
      if (first_dependent_column(Xe) < 0 && n > P + 3) {
        const LeastSquares ext = solve(Xe, target);
        const Eigen::Vector3d s2_ext =
            fit.noise_given ? s2 : Eigen::Vector3d(ext.rss / static_cast<double>(n - P - 2));
        ch.linearity_chi2 = ((ls.rss - ext.rss).array() / s2_ext.array()).sum();
        ch.linearity_dof = 6;
        ch.linearity_chi2_p = chi_square_upper_tail(std::max(0.0, *ch.linearity_chi2), 6.0);
      }
    }
    fit.channels.push_back(ch);
  }

  if (!fit.calibration_given) {
    // K and b from the base columns (B − B̄, 1): b = c − K·B̄; their covariance as fit_vector forms it.
    VectorCalibration& v = fit.calibration;
    v.n_samples = v.n_used = static_cast<std::size_t>(n);
    v.K = ls.coef.topRows(3).transpose();
    const Eigen::Vector3d c = ls.coef.row(3).transpose();
    const Eigen::Vector3d& B_mean = d.reference_mean;
    v.b = c - v.K * B_mean;
    v.residual_rms_uT = fit.residual_rms_uT;
    Eigen::Matrix<double, 12, 12> cov = Eigen::Matrix<double, 12, 12>::Zero();
    for (int a = 0; a < 3; ++a) {
      Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
      t.block<1, 3>(3, 0) = -B_mean.transpose();
      const Eigen::Matrix4d cc = s2[a] * t * ls.xtx_inv.topLeftCorner(4, 4) * t.transpose();
      cov.block<3, 3>(3 * a, 3 * a) = cc.topLeftCorner<3, 3>();
      cov.block<3, 1>(3 * a, 9 + a) = cc.block<3, 1>(0, 3);
      cov.block<1, 3>(9 + a, 3 * a) = cc.block<1, 3>(3, 0);
      cov(9 + a, 9 + a) = cc(3, 3);
    }
    complete_vector_calibration(v, cov);
  }
  return fit;
}

// RMS of |Kc·(raw − disturbances) + bc − B|.
void set_vector_residual(DisturbanceFit& fit, const Samples& raw, const Samples& reference,
                         const DisturbanceInput& input) {
  const Samples off =
      remove_disturbances(raw, fit, input.current_A, remanence_state(input.current_A, zero_tolerances(input)));
  const Samples h = (fit.calibration.Kc * off).colwise() + fit.calibration.bc;
  fit.calibration.vector_residual_rms_uT =
      std::sqrt((h - reference).colwise().squaredNorm().sum() / static_cast<double>(raw.cols()));
}

}  // namespace

Eigen::VectorXd zero_tolerances(const DisturbanceInput& input) {
  Eigen::VectorXd tol(input.current_A.rows());
  for (Eigen::Index j = 0; j < tol.size(); ++j)
    tol[j] = input.zero_tolerance_A ? *input.zero_tolerance_A : 0.01 * input.current_A.row(j).cwiseAbs().maxCoeff();
  return tol;
}

Eigen::MatrixXd remanence_state(const Eigen::MatrixXd& current_A, const Eigen::VectorXd& zero_tolerance_A) {
  Eigen::MatrixXd s = Eigen::MatrixXd::Zero(current_A.rows(), current_A.cols());
  for (Eigen::Index j = 0; j < current_A.rows(); ++j) {
    double last = 0;  // sign of the last current that was on
    for (Eigen::Index i = 0; i < current_A.cols(); ++i) {
      const double c = current_A(j, i);
      if (std::abs(c) > zero_tolerance_A[j])
        last = c > 0 ? 1.0 : -1.0;
      else
        s(j, i) = last;
    }
  }
  return s;
}

DisturbanceFit fit_vector_with_disturbances(const Samples& raw, const Samples& reference,
                                            const DisturbanceInput& input) {
  check_input(raw, reference, input);
  const Eigen::Index n = raw.cols();
  const Eigen::Vector3d B_mean = reference.rowwise().mean();
  Design d;
  d.base.resize(n, 4);
  d.base.leftCols(3) = (reference.colwise() - B_mean).transpose();
  d.base.col(3).setOnes();
  d.reference_mean = B_mean;
  DisturbanceFit fit = fit_common(raw.transpose(), std::move(d), input, DisturbanceFit{});
  set_vector_residual(fit, raw, reference, input);
  return fit;
}

DisturbanceFit fit_disturbances_given(const Samples& raw, const Samples& reference, const Eigen::Matrix3d& K,
                                      const Eigen::Vector3d& b, const DisturbanceInput& input) {
  check_input(raw, reference, input);
  if (!K.allFinite() || !b.allFinite()) throw std::invalid_argument("K and b must be finite");
  DisturbanceFit fit;
  fit.calibration_given = true;
  VectorCalibration& v = fit.calibration;
  v.K = K;
  v.b = b;
  v.n_samples = v.n_used = static_cast<std::size_t>(raw.cols());
  complete_vector_calibration(v, Eigen::Matrix<double, 12, 12>::Zero());
  Design d;
  d.base.resize(raw.cols(), 0);
  const Eigen::MatrixXd target = ((raw - K * reference).colwise() - b).transpose();
  fit = fit_common(target, std::move(d), input, std::move(fit));
  set_vector_residual(fit, raw, reference, input);
  return fit;
}

Samples remove_disturbances(const Samples& raw, const DisturbanceFit& fit, const Eigen::MatrixXd& current_A,
                            const Eigen::MatrixXd& state) {
  if (current_A.rows() != static_cast<Eigen::Index>(fit.channels.size()) || current_A.cols() != raw.cols())
    throw std::invalid_argument("one current per channel and sample");
  if (state.size() != 0 && (state.rows() != current_A.rows() || state.cols() != raw.cols()))
    throw std::invalid_argument("one remanence state per channel and sample");
  Samples out = raw;
  for (std::size_t j = 0; j < fit.channels.size(); ++j) {
    const auto& ch = fit.channels[j];
    const auto row = static_cast<Eigen::Index>(j);
    out -= ch.coupling_uT_per_A * current_A.row(row);
    if (ch.remanence_uT && state.size() != 0) out -= *ch.remanence_uT * state.row(row);
  }
  return out;
}

}  // namespace hh::calib
