// SPDX-License-Identifier: MIT
#include "analysis/temperature_coefficients.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>
#include <Eigen/QR>
#include <fmt/format.h>

#include "analysis/dwell_mean.hpp"
#include "common/eigen_json.hpp"

namespace hh::analysis {
namespace {

constexpr int kDirectionTerms = 16;

using store::SetpointRole;

Eigen::Vector3d commanded_of(const store::SetpointRecord& p, const std::map<int, Eigen::Vector3d>& commanded) {
  const auto over = commanded.find(p.index);
  return over != commanded.end() ? over->second : p.commanded_uT;
}

// Ordinary least squares y ≈ X·β: coefficients and their covariance from the residuals.
struct LeastSquares {
  Eigen::VectorXd beta;
  Eigen::MatrixXd cov;
};
LeastSquares least_squares(const Eigen::MatrixXd& X, const Eigen::VectorXd& y) {
  LeastSquares r;
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(X);
  r.beta = qr.solve(y);
  const double dof = double(X.rows() - X.cols());
  const double s2 = dof > 0 ? (y - X * r.beta).squaredNorm() / dof : 0;
  r.cov = s2 * (X.transpose() * X).inverse();
  return r;
}

// The same fit with its covariance robust to residuals correlated in time (Newey & West 1987, Bartlett weights
// over `lags` neighbours; rows in time order): the sweep's low-slew order ties the direction of B to time, so a
// slowly wandering residual (1/f noise, unmodelled nonlinearity) is not independent from row to row.
LeastSquares least_squares_hac(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, int lags) {
  LeastSquares r = least_squares(X, y);
  const Eigen::VectorXd e = y - X * r.beta;
  const Eigen::Index N = X.rows(), P = X.cols();
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(P, P);
  for (Eigen::Index t = 0; t < N; ++t) S += e(t) * e(t) * X.row(t).transpose() * X.row(t);
  for (int l = 1; l <= lags; ++l) {
    const double w = 1.0 - double(l) / double(lags + 1);
    Eigen::MatrixXd G = Eigen::MatrixXd::Zero(P, P);
    for (Eigen::Index t = l; t < N; ++t) G += e(t) * e(t - l) * X.row(t).transpose() * X.row(t - l);
    S += w * (G + G.transpose());
  }
  const Eigen::MatrixXd B = (X.transpose() * X).inverse();
  const double dof = double(N) / double(N - P);
  r.cov = dof * B * S * B;
  return r;
}

// 1, the direction u = B/|B|, its quadratic and cubic monomials (less those a unit vector makes redundant).
Eigen::RowVectorXd direction_terms(const Eigen::Vector3d& B) {
  const Eigen::Vector3d u = B.norm() > 0 ? Eigen::Vector3d(B / B.norm()) : Eigen::Vector3d::Zero();
  const double x = u.x(), y = u.y(), z = u.z();
  Eigen::RowVectorXd r(kDirectionTerms);
  r << 1, x, y, z, x * x, y * y, x * y, x * z, y * z, x * x * x, y * y * y, x * x * y, x * y * y, x * x * z,
      y * y * z, x * y * z;
  return r;
}

}  // namespace

std::optional<BoardTemperature> board_temperature(const std::vector<store::SampleRecord>& samples,
                                                  const RunRecord& run) {
  std::map<int, double> reading;  // one per set point: the channel is read while the cage settles
  for (const auto& s : samples)
    if (s.temperature_C && std::isfinite(*s.temperature_C)) reading.try_emplace(s.setpoint, *s.temperature_C);
  std::vector<double> t, T;
  for (const auto& [index, value] : reading)
    if (const auto* p = run.setpoint(index)) {
      t.push_back(p->t_start_s);
      T.push_back(value);
    }
  if (t.size() < 10) return std::nullopt;
  BoardTemperature b{Polynomial(t, T, kTemperatureSmoothingDegree), 0, t.size()};
  double lo = b.smoothed(t[0]), hi = lo;
  for (const double ti : t) {
    lo = std::min(lo, b.smoothed(ti));
    hi = std::max(hi, b.smoothed(ti));
  }
  b.spread_C = hi - lo;
  return b;
}

void fit_temperature_scale(TemperatureCoefficients& c, const std::optional<BoardTemperature>& temperature,
                           const SensorSamples& d, const RunRecord& run,
                           const std::map<int, Eigen::Vector3d>& commanded) {
  c.smoothing_degree = kTemperatureSmoothingDegree;
  if (!temperature) {
    c.reason = "the samples carry no board temperature";
    return;
  }
  c.spread_C = temperature->spread_C;
  if (temperature->spread_C < kMinTempcoSpreadC) {
    c.reason = fmt::format(
        "the board temperature spans {:.2f} °C over the campaign, below the {:.1f} °C needed for a temperature "
        "coefficient (a longer campaign, or one that starts at power-on and covers the warm-up, gives more)",
        temperature->spread_C, kMinTempcoSpreadC);
    return;
  }
  struct Point {
    Eigen::Vector3d raw, B;
    double T;
  };
  std::vector<Point> points;
  for (const auto& [index, samples] : d.raw_by_setpoint) {
    const auto* p = run.setpoint(index);
    if (!p || samples.empty() || (p->role != SetpointRole::fit && p->role != SetpointRole::holdout)) continue;
    points.push_back({dwell_mean(samples).mean, commanded_of(*p, commanded),
                      temperature->smoothed(0.5 * (p->t_start_s + p->t_end_s))});
  }
  constexpr std::size_t kParameters = 13;
  if (points.size() < 4 * kParameters) {
    c.reason = fmt::format("{} sphere-sweep set points, too few for the temperature terms", points.size());
    return;
  }
  double T0 = 0;
  for (const auto& p : points) T0 += p.T / double(points.size());
  const auto N = static_cast<Eigen::Index>(points.size());
  // The design: the temperature must not be a function of the field's direction, or whatever else changes in
  // time (1/f noise, the drift correction's residual: bench/runner/tempco.toml's Monte Carlo, docs/figures.md)
  // is taken for ΔT·B.
  {
    Eigen::MatrixXd D(N, kDirectionTerms);
    Eigen::VectorXd dT(N);
    for (Eigen::Index i = 0; i < N; ++i) {
      D.row(i) = direction_terms(points[std::size_t(i)].B);
      dT(i) = points[std::size_t(i)].T - T0;
    }
    const Eigen::VectorXd residual = dT - D * D.colPivHouseholderQr().solve(dT);
    c.direction_r2 = dT.squaredNorm() > 0 ? 1 - residual.squaredNorm() / dT.squaredNorm() : 1.0;
  }
  if (c.direction_r2 > kMaxTempcoDirectionR2) {
    c.reason = fmt::format(
        "not determined: the sweep's order ties the field's direction to time, as the warm-up is tied to it "
        "({:.0f} % of the board temperature's variance over the set points is a smooth function of the "
        "direction, above {:.0f} %), so whatever depends on both (1/f noise, the drift correction's residual) "
        "cannot be told from a temperature coefficient: visit the directions repeatedly over the campaign "
        "(several short sphere sweeps, as bench/runner/tempco.toml)",
        100 * c.direction_r2, 100 * kMaxTempcoDirectionR2);
    return;
  }
  Eigen::MatrixXd X(N, kParameters);
  for (Eigen::Index i = 0; i < N; ++i) {
    const auto& p = points[std::size_t(i)];
    const double dT = p.T - T0;
    const Eigen::Vector3d& B = p.B;
    X.row(i) << B.x(), B.y(), B.z(), 1, dT * B.x(), dT * B.y(), dT * B.z(), dT, B.x() * B.x(), B.y() * B.y(),
        B.x() * B.y(), B.x() * B.z(), B.y() * B.z();
  }
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::VectorXd y(N);
    for (Eigen::Index i = 0; i < N; ++i) y(i) = points[std::size_t(i)].raw[axis];
    const LeastSquares f = least_squares_hac(X, y, kTemperatureHacLags);
    const Eigen::Vector3d k = f.beta.segment<3>(0);
    const Eigen::Vector3d u = k / k.squaredNorm();
    c.scale_per_C[axis] = f.beta.segment<3>(4).dot(u);
    c.scale_sigma_per_C[axis] = std::sqrt(u.dot(f.cov.block<3, 3>(4, 4) * u));
  }
  c.reference_C = T0;
  c.n_samples = points.size();
  c.estimated = true;
}

void fit_temperature_offset(TemperatureCoefficients& c, const BoardTemperature& temperature,
                            const ModelCalibration& model, const std::map<int, Eigen::Vector3d>& ambient,
                            const std::string& reference_name, const ModelCalibration& reference_model,
                            const std::map<int, Eigen::Vector3d>& reference_ambient, const RunRecord& run) {
  std::vector<double> dT;
  std::vector<Eigen::Vector3d> diff;
  Eigen::Vector3d mean_reading = Eigen::Vector3d::Zero();
  for (const auto& [index, raw] : ambient) {
    const auto other = reference_ambient.find(index);
    const auto* p = run.setpoint(index);
    if (other == reference_ambient.end() || !p) continue;
    const Eigen::Vector3d h = model.alignment * (model.Kc * raw + model.bc);
    const Eigen::Vector3d g = reference_model.alignment * (reference_model.Kc * other->second + reference_model.bc);
    diff.push_back(h - g);
    dT.push_back(temperature.smoothed(0.5 * (p->t_start_s + p->t_end_s)) - c.reference_C);
    mean_reading += raw;
  }
  if (diff.size() < 5) return;
  mean_reading /= double(diff.size());
  const auto N = static_cast<Eigen::Index>(diff.size());
  Eigen::MatrixXd X(N, 2);
  for (Eigen::Index i = 0; i < N; ++i) X.row(i) << 1, dT[std::size_t(i)];
  Eigen::Vector3d slope, slope_var;
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::VectorXd y(N);
    for (Eigen::Index i = 0; i < N; ++i) y(i) = diff[std::size_t(i)][axis];
    const LeastSquares f = least_squares(X, y);
    slope[axis] = f.beta(1);
    slope_var[axis] = f.cov(1, 1);
  }
  // Back to this sensor's raw axes (reading change = Kc⁻¹ · calibrated change), then the scale coefficient's
  // share of the check readings' change removed.
  const Eigen::Matrix3d to_raw = (model.alignment * model.Kc).inverse();
  const Eigen::Vector3d D = to_raw * slope;
  const Eigen::Matrix3d cov = to_raw * slope_var.asDiagonal() * to_raw.transpose();
  c.offset_uT_per_C = D - c.scale_per_C.cwiseProduct(mean_reading);
  c.offset_sigma_uT_per_C =
      (cov.diagonal() + mean_reading.cwiseProduct(c.scale_sigma_per_C).cwiseAbs2()).cwiseSqrt().eval();
  c.offset_reference = reference_name;
  c.n_checks = diff.size();
  Eigen::Vector3d ref_mean = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (const auto& [index, raw] : reference_ambient)
    if (ambient.count(index)) {
      ref_mean += raw;
      ++n;
    }
  if (n) c.reference_mean_reading_uT = ref_mean / double(n);
}

void temperature_truth(TemperatureCoefficients& c, const store::SensorTruth& sensor,
                       const store::SensorTruth* reference) {
  const auto& j = sensor.details;
  if (!j.contains("sensitivity_tempco_per_C") || !j.contains("board_offset_tempco_uT_per_C")) return;
  c.truth_scale_per_C = vector3_of(j.at("sensitivity_tempco_per_C"), "sensitivity_tempco_per_C");
  c.truth_chip_offset_uT_per_C = vector3_of(j.at("board_offset_tempco_uT_per_C"), "board_offset_tempco_uT_per_C");
  if (!reference || !c.offset_uT_per_C) return;
  const auto& r = reference->details;
  if (!r.contains("sensitivity_tempco_per_C") || !r.contains("board_offset_tempco_uT_per_C")) return;
  const Eigen::Vector3d alpha_r = vector3_of(r.at("sensitivity_tempco_per_C"), "sensitivity_tempco_per_C");
  const Eigen::Vector3d beta_r = vector3_of(r.at("board_offset_tempco_uT_per_C"), "board_offset_tempco_uT_per_C");
  // The reference's reading change per °C at the checks, in this sensor's axes (both boards share the plate's
  // temperature change).
  const Eigen::Vector3d reference_change = alpha_r.cwiseProduct(c.reference_mean_reading_uT) + beta_r;
  c.truth_offset_uT_per_C =
      (*c.truth_chip_offset_uT_per_C - sensor.K * reference->K.inverse() * reference_change).eval();
}

}  // namespace hh::analysis
