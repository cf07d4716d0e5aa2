// SPDX-License-Identifier: MIT
#include "calib/robust_vector_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <Eigen/LU>

#include "calib/chi_square.hpp"
#include "calib/errors.hpp"
#include "calib/robust_scale.hpp"
#include "calib/robust_start.hpp"

namespace hh::calib {
namespace {

// The calibration direction as a linear model of P regressors per sample: B ≈ coefᵀ·x(i), with x built in a
// frame (centre and scale from medians) that keeps the small solves well conditioned whatever the units.
template <int P>
struct Design {
  Eigen::Matrix<double, P, Eigen::Dynamic> x;  // one column per sample
};

template <int P>
using Coef = Eigen::Matrix<double, P, 3>;

// The candidate through a minimal subset: P samples, P equations per axis; none when they are degenerate.
template <int P>
std::optional<Coef<P>> exact_fit(const Design<P>& d, const Samples& reference, const std::size_t* idx) {
  Eigen::Matrix<double, P, P> a;
  Eigen::Matrix<double, P, 3> y;
  for (int k = 0; k < P; ++k) {
    a.row(k) = d.x.col(static_cast<Eigen::Index>(idx[k])).transpose();
    y.row(k) = reference.col(static_cast<Eigen::Index>(idx[k])).transpose();
  }
  const Eigen::PartialPivLU<Eigen::Matrix<double, P, P>> lu(a);
  if (!(lu.rcond() > 1e-10)) return std::nullopt;
  Coef<P> c = lu.solve(y);
  if (!c.allFinite()) return std::nullopt;
  return c;
}

// P(χ²(3) > q) = p, by bisection on the monotone tail.
double chi2_3_quantile_upper(double p) {
  double lo = 0, hi = 200;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (chi_square_upper_tail(mid, 3) > p ? lo : hi) = mid;
  }
  return hi;
}

// Steps 1 and 2 of the header: the first inliers.
template <int P>
std::vector<std::uint8_t> least_median_inliers(const Design<P>& d, const Samples& reference, int trials,
                                               std::size_t& n_inliers) {
  const auto n = static_cast<std::size_t>(reference.cols());
  std::mt19937_64 rng(0x564c4d53u);  // fixed: the same data always give the same start
  const std::vector<std::size_t> evaluate = median_subset(n, rng);
  std::vector<std::size_t> pool(n);
  for (std::size_t i = 0; i < n; ++i) pool[i] = i;
  auto r2_of = [&](const Coef<P>& c, std::size_t i) {
    const auto k = static_cast<Eigen::Index>(i);
    return (c.transpose() * d.x.col(k) - reference.col(k)).squaredNorm();
  };
  std::optional<Coef<P>> best;
  double best_median = std::numeric_limits<double>::infinity();
  Eigen::VectorXd r2(static_cast<Eigen::Index>(evaluate.size()));
  std::size_t idx[P];
  for (int t = 0; t < trials; ++t) {
    draw_subset(rng, pool, P, idx);
    const std::optional<Coef<P>> c = exact_fit(d, reference, idx);
    if (!c) continue;
    for (std::size_t k = 0; k < evaluate.size(); ++k) r2[static_cast<Eigen::Index>(k)] = r2_of(*c, evaluate[k]);
    const double m = median_in_place(r2);
    if (m < best_median) {
      best_median = m;
      best = c;
    }
  }
  if (!best)
    throw CalibrationRefused("robust fit: no " + std::to_string(P) +
                             " samples determine a calibration (the reference fields do not span three dimensions" +
                             (P > 4 ? std::string(" at varying temperature)") : std::string(")")));
  // |h − B|² of Gaussian residuals is σ²·χ²(3), whose median is 2.366σ²: the LMedS scale per axis.
  const double chi2_3_median = chi2_3_quantile_upper(0.5);
  // (The χ² median takes the place of the one-dimensional 1.4826; Rousseeuw's small-sample factor is kept.)
  const double s =
      (1.0 + 5.0 / std::max(1.0, static_cast<double>(evaluate.size()) - P)) * std::sqrt(best_median / chi2_3_median);
  const double band2 = chi2_3_quantile_upper(std::erfc(kStartBand / std::sqrt(2.0))) * s * s;
  std::vector<std::uint8_t> inlier(n, 0);
  n_inliers = 0;
  for (std::size_t i = 0; i < n; ++i) {
    inlier[i] = r2_of(*best, i) <= std::max(band2, 1e-24);
    n_inliers += inlier[i];
  }
  return inlier;
}

Samples select(const Samples& m, const std::vector<std::uint8_t>& keep, std::size_t count) {
  Samples out(3, static_cast<Eigen::Index>(count));
  for (Eigen::Index i = 0, j = 0; i < m.cols(); ++i)
    if (keep[static_cast<std::size_t>(i)]) out.col(j++) = m.col(i);
  return out;
}

Eigen::VectorXd select(const Eigen::VectorXd& v, const std::vector<std::uint8_t>& keep, std::size_t count) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(count));
  for (Eigen::Index i = 0, j = 0; i < v.size(); ++i)
    if (keep[static_cast<std::size_t>(i)]) out[j++] = v[i];
  return out;
}

// Step 3: `fit(inlier, count)` fits the kept samples, `residual(fit, i)` is h − B of sample i under it.
template <typename Fit, typename FitKept, typename Residual>
Fit trim(std::vector<std::uint8_t> inlier, std::size_t kept, int parameters, FitKept fit_kept, Residual residual,
         std::vector<std::size_t>& outliers) {
  const std::size_t n = inlier.size();
  auto refuse_if_few = [&](std::size_t k) {
    if (k <= static_cast<std::size_t>(parameters) || k < n / 2)
      throw CalibrationRefused("robust fit: only " + std::to_string(k) + " of " + std::to_string(n) +
                               " samples agree with one calibration against their reference");
  };
  refuse_if_few(kept);
  const double threshold = outlier_threshold(3 * n);  // three axes per sample
  Fit fit = fit_kept(inlier, kept);
  for (int round = 0; round < 20; ++round) {
    Eigen::Matrix3Xd r(3, static_cast<Eigen::Index>(n));
    for (std::size_t i = 0; i < n; ++i) r.col(static_cast<Eigen::Index>(i)) = residual(fit, i);
    const Samples r_in = select(r, inlier, kept);
    Eigen::Vector3d sigma;
    for (int a = 0; a < 3; ++a) sigma[a] = mad_sigma(r_in.row(a).transpose());
    sigma = sigma.cwiseMax(1e-12 * std::max(1.0, r_in.cwiseAbs().maxCoeff()));
    std::vector<std::uint8_t> next(n);
    std::size_t k = 0;
    for (std::size_t i = 0; i < n; ++i) {
      next[i] = (r.col(static_cast<Eigen::Index>(i)).cwiseAbs().array() <= threshold * sigma.array()).all();
      k += next[i];
    }
    if (next == inlier) break;
    refuse_if_few(k);
    inlier = std::move(next);
    kept = k;
    fit = fit_kept(inlier, kept);
  }
  outliers.clear();
  for (std::size_t i = 0; i < n; ++i)
    if (!inlier[i]) outliers.push_back(i);
  return fit;
}

// The frame of the raw samples: median centre and median distance from it.
struct Frame {
  Eigen::Vector3d centre;
  double scale;
};

Frame frame_of(const Samples& raw) {
  Frame f;
  for (int a = 0; a < 3; ++a) f.centre[a] = median(raw.row(a).transpose());
  f.scale = median((raw.colwise() - f.centre).colwise().norm().transpose());
  if (!(f.scale > 0)) f.scale = 1.0;
  return f;
}

void check_inputs(const Samples& raw, const Samples& reference, Eigen::Index min_samples, const char* what) {
  if (raw.cols() != reference.cols()) throw std::invalid_argument("raw and reference sample counts differ");
  if (raw.cols() < min_samples)
    throw CalibrationRefused(std::string(what) + " needs at least " + std::to_string(min_samples) + " samples");
  if (!raw.allFinite() || !reference.allFinite())
    throw CalibrationRefused(std::string(what) + " got a non-finite raw or reference value");
}

}  // namespace

VectorCalibration fit_vector_robust(const Samples& raw, const Samples& reference) {
  check_inputs(raw, reference, 5, "the robust vector fit");
  const auto n = static_cast<std::size_t>(raw.cols());
  const Frame f = frame_of(raw);
  Design<4> d;
  d.x.resize(4, raw.cols());
  d.x.topRows<3>() = (raw.colwise() - f.centre) / f.scale;
  d.x.row(3).setOnes();
  std::size_t kept = 0;
  std::vector<std::uint8_t> inlier = least_median_inliers(d, reference, kVectorTrials, kept);
  std::vector<std::size_t> outliers;
  VectorCalibration v = trim<VectorCalibration>(
      std::move(inlier), kept, 4,
      [&](const std::vector<std::uint8_t>& keep, std::size_t count) {
        return fit_vector(select(raw, keep, count), select(reference, keep, count));
      },
      [&](const VectorCalibration& c, std::size_t i) -> Eigen::Vector3d {
        const auto k = static_cast<Eigen::Index>(i);
        return c.Kc * raw.col(k) + c.bc - reference.col(k);
      },
      outliers);
  v.outliers = std::move(outliers);
  v.n_samples = n;
  v.n_used = n - v.outliers.size();
  return v;
}

TemperatureCalibration fit_vector_with_temperature_robust(const Samples& raw, const Samples& reference,
                                                          const Eigen::VectorXd& temperature_C,
                                                          std::optional<double> reference_temperature_C) {
  check_inputs(raw, reference, 9, "the robust temperature vector fit");
  if (temperature_C.size() != raw.cols()) throw std::invalid_argument("raw and temperature sample counts differ");
  if (!temperature_C.allFinite())
    throw CalibrationRefused("the robust temperature vector fit got a non-finite temperature");
  const auto n = static_cast<std::size_t>(raw.cols());
  const Frame f = frame_of(raw);
  const double T_mid = median(temperature_C);
  const double T_scale = std::max(1.4826 * median((temperature_C.array() - T_mid).abs().matrix()), 1e-3);
  Design<8> d;
  d.x.resize(8, raw.cols());
  for (Eigen::Index i = 0; i < raw.cols(); ++i) {
    const Eigen::Vector3d u = (raw.col(i) - f.centre) / f.scale;
    const double dT = (temperature_C[i] - T_mid) / T_scale;
    d.x.col(i) << u, 1.0, dT * u, dT;
  }
  std::size_t kept = 0;
  std::vector<std::uint8_t> inlier = least_median_inliers(d, reference, kTemperatureVectorTrials, kept);
  std::vector<std::size_t> outliers;
  TemperatureCalibration t = trim<TemperatureCalibration>(
      std::move(inlier), kept, 8,
      [&](const std::vector<std::uint8_t>& keep, std::size_t count) {
        return fit_vector_with_temperature(select(raw, keep, count), select(reference, keep, count),
                                           select(temperature_C, keep, count), reference_temperature_C);
      },
      [&](const TemperatureCalibration& c, std::size_t i) -> Eigen::Vector3d {
        const auto k = static_cast<Eigen::Index>(i);
        const double dT = temperature_C[k] - c.reference_temperature_C;
        return (c.Kc + dT * c.Kc_per_C) * raw.col(k) + c.bc + dT * c.bc_per_C - reference.col(k);
      },
      outliers);
  t.outliers = std::move(outliers);
  t.n_samples = n;
  t.n_used = n - t.outliers.size();
  return t;
}

}  // namespace hh::calib
