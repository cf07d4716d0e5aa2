// SPDX-License-Identifier: MIT
#include "calib/calibrate.hpp"

#include <cmath>
#include <future>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "calib/algebraic_fit.hpp"
#include "calib/chi_square.hpp"
#include "calib/coverage.hpp"
#include "calib/data_checks.hpp"
#include "calib/errors.hpp"
#include "calib/geometric_fit.hpp"
#include "calib/numeric_format.hpp"
#include "calib/robust_scale.hpp"
#include "calib/robust_start.hpp"
#include "calib/scale_bias.hpp"
#include "calib/uncertainty.hpp"

namespace hh::calib {

namespace {

// What the residuals are measured against: a free H0 (the algebraic start's), a given one, or one per sample.
struct Magnitude {
  std::optional<double> constant;
  const Eigen::VectorXd* per_sample = nullptr;
  [[nodiscard]] bool known() const { return constant || per_sample; }
};

// A fit in its gauge: H0 is the value held during the fit (the given magnitude, or the algebraic start's).
struct Fit {
  Shape shape = Shape::symmetric;
  bool unrefined_hu2019 = false;  // the published algebraic diagonal fit, unrefined
  std::optional<AxisAlignedFit> algebraic_start;
  Eigen::Matrix3d Kc;
  Eigen::Vector3d bc;
  double H0 = 0;
  double rss = 0;
  int iterations = 0;
};

// One candidate model fitted to `raw`: the published diagonal, the refined axis-aligned ellipsoid, or the full one.
enum class Candidate { hu2019_diagonal, refined_diagonal, full };

Fit fit_candidate(const Samples& raw, Candidate candidate, const Magnitude& magnitude) {
  // The published equations have no per-sample magnitude: with one, the axis-aligned fit is refined.
  if (candidate == Candidate::hu2019_diagonal && magnitude.per_sample) candidate = Candidate::refined_diagonal;
  Fit fit;
  SphereMap start;
  if (candidate == Candidate::full) {
    start = sphere_map_of(fit_general_ellipsoid(raw));
  } else {
    fit.algebraic_start = fit_axis_aligned_ellipsoid(raw);
    start = sphere_map_of(*fit.algebraic_start);
  }
  if (magnitude.known()) {
    // The same ellipsoid mapped onto a sphere of the given radius (the mean, for per-sample magnitudes).
    const double target = magnitude.constant ? *magnitude.constant : magnitude.per_sample->mean();
    const double k = target / start.H0;
    start = {k * start.Kc, k * start.bc, target};
  }
  fit.shape = candidate == Candidate::full ? Shape::symmetric : Shape::diagonal;
  if (candidate == Candidate::hu2019_diagonal) {
    fit.unrefined_hu2019 = true;
    fit.Kc = start.Kc;
    fit.bc = start.bc;
    fit.H0 = start.H0;
    fit.rss = residuals(raw, fit.Kc, fit.bc, fit.H0).squaredNorm();
    return fit;
  }
  const GeometricFit g =
      refine_geometric(raw, fit.shape, start.Kc, start.bc,
                       magnitude.per_sample ? Radius(start.H0, *magnitude.per_sample) : Radius(start.H0));
  if (!g.Kc.allFinite() || !g.bc.allFinite() || !std::isfinite(g.rss))
    throw CalibrationRefused("the geometric refinement diverged: the samples do not determine an ellipsoid");
  fit.Kc = g.Kc;
  fit.bc = g.bc;
  fit.H0 = g.H0;
  fit.rss = g.rss;
  fit.iterations = g.iterations;
  return fit;
}

double bic(double rss, double n, int parameters) { return n * std::log(rss / n) + parameters * std::log(n); }

struct Selected {
  Fit fit;
  Model fitted_model;
  std::optional<std::string> reason;
};

// The model asked for; for auto, the axis-aligned and the full ellipsoid both refined on the geometric
// residual and compared by the Bayesian information criterion BIC = N ln(RSS/N) + p ln N.
Selected fit_model(const Samples& raw, Model model, const Magnitude& magnitude) {
  if (model == Model::diagonal)
    return {fit_candidate(raw, Candidate::hu2019_diagonal, magnitude), Model::diagonal, {}};
  if (model == Model::full) return {fit_candidate(raw, Candidate::full, magnitude), Model::full, {}};
  const Fit diag = fit_candidate(raw, Candidate::refined_diagonal, magnitude);
  const Fit full = fit_candidate(raw, Candidate::full, magnitude);
  const double n = static_cast<double>(raw.cols());
  const double bic_diag = bic(diag.rss, n, 6), bic_full = bic(full.rss, n, 9);
  const bool choose_full = bic_full < bic_diag;
  std::string reason =
      std::string(choose_full ? "full" : "diagonal") + ": BIC " + fmt_g(choose_full ? bic_full : bic_diag, 8) +
      " vs " + fmt_g(choose_full ? bic_diag : bic_full, 8) + " (ΔBIC " + fmt_g(std::abs(bic_full - bic_diag), 4) +
      "; both refined on the geometric residual, RSS " + fmt_g(diag.rss, 4) + " µT² with 6 " + "parameters vs " +
      fmt_g(full.rss, 4) + " µT² with 9, N = " + std::to_string(raw.cols()) + "): " +
      (choose_full ? "the cross terms (soft iron or misalignment) are significant"
                   : "the cross terms do not reduce the residual enough to be significant");
  return {choose_full ? full : diag, choose_full ? Model::full : Model::diagonal, reason};
}

// Copy of the columns flagged in `keep`.
Samples select(const Samples& raw, const std::vector<std::uint8_t>& keep, std::size_t count) {
  Samples out(3, static_cast<Eigen::Index>(count));
  Eigen::Index j = 0;
  for (Eigen::Index i = 0; i < raw.cols(); ++i)
    if (keep[static_cast<std::size_t>(i)]) out.col(j++) = raw.col(i);
  return out;
}

Eigen::VectorXd select(const Eigen::VectorXd& values, const std::vector<std::uint8_t>& keep, std::size_t count) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(count));
  Eigen::Index j = 0;
  for (Eigen::Index i = 0; i < values.size(); ++i)
    if (keep[static_cast<std::size_t>(i)]) out[j++] = values[i];
  return out;
}

struct Screened {
  Selected selected;
  std::vector<std::uint8_t> inlier;
  std::vector<std::size_t> outliers;
  Samples used;
  Eigen::VectorXd used_magnitudes;  // per-sample magnitudes of `used`, when given
};

// Residuals in raw-noise units: raw noise of per-axis σ reaches the radial residual of sample i with standard
// deviation σ·|Kcᵀuᵢ| (uᵢ the calibrated direction), so rᵢ/|Kcᵀuᵢ| has one scale in every direction however
// anisotropic Kc is.
Eigen::VectorXd studentized_residuals(const Samples& raw, const Fit& fit, const Radius& H0) {
  Eigen::VectorXd z(raw.cols());
  for (Eigen::Index i = 0; i < raw.cols(); ++i) {
    const Eigen::Vector3d h = fit.Kc * raw.col(i) + fit.bc;
    const double rho = h.norm();
    const double w = rho > 0 ? (fit.Kc.transpose() * (h / rho)).norm() : 1.0;
    z[i] = (rho - H0[i]) / w;
  }
  return z;
}

// The robust fit: a least-median-of-squares start (robust_start.hpp) that no fit of all samples can spoil,
// then iterated trimming: fit the inliers, flag every sample beyond outlier_threshold(N) robust sigmas of
// the fit (the MAD of the inliers' studentized residuals), refit, until the flagged set no longer changes.
Screened robust_fit(const Samples& raw, Model model, const Magnitude& magnitude, int parameters) {
  const auto n = static_cast<std::size_t>(raw.cols());
  const RobustStart start = least_median_start(raw, model == Model::diagonal, magnitude.per_sample);
  auto refuse_if_few = [&](std::size_t kept) {
    if (kept <= static_cast<std::size_t>(parameters) || kept < n / 2)
      throw CalibrationRefused("robust fit: only " + std::to_string(kept) + " of " + std::to_string(n) +
                               " samples are consistent with one ellipsoid");
  };
  refuse_if_few(start.n_inliers);
  std::vector<std::uint8_t> inlier = start.inlier;
  Samples used = select(raw, inlier, start.n_inliers);
  Eigen::VectorXd used_magnitudes;
  Magnitude used_magnitude = magnitude;
  auto select_magnitudes = [&](std::size_t kept) {
    if (!magnitude.per_sample) return;
    used_magnitudes = select(*magnitude.per_sample, inlier, kept);
    used_magnitude.per_sample = &used_magnitudes;
  };
  select_magnitudes(start.n_inliers);
  check_samples(used, parameters);
  Selected selected = fit_model(used, model, used_magnitude);
  const double threshold = outlier_threshold(n);
  const Radius all_radius = magnitude.per_sample ? Radius(0.0, *magnitude.per_sample) : Radius(0.0);
  for (int round = 0; round < 20; ++round) {
    const Radius radius = magnitude.per_sample ? all_radius : Radius(selected.fit.H0);
    const Eigen::VectorXd z = studentized_residuals(raw, selected.fit, radius);
    Eigen::VectorXd z_in(used.cols());
    for (std::size_t i = 0, j = 0; i < n; ++i)
      if (inlier[i]) z_in[static_cast<Eigen::Index>(j++)] = z[static_cast<Eigen::Index>(i)];
    const double sigma = std::max(mad_sigma(z_in), 1e-9 * selected.fit.H0);
    std::vector<std::uint8_t> next(n);
    std::size_t kept = 0;
    for (std::size_t i = 0; i < n; ++i) {
      next[i] = std::abs(z[static_cast<Eigen::Index>(i)]) <= threshold * sigma;
      kept += next[i];
    }
    if (next == inlier) break;
    refuse_if_few(kept);
    inlier = std::move(next);
    used = select(raw, inlier, kept);
    select_magnitudes(kept);
    check_samples(used, parameters);
    selected = fit_model(used, model, used_magnitude);
  }
  Screened out{std::move(selected), std::move(inlier), {}, std::move(used), std::move(used_magnitudes)};
  for (std::size_t i = 0; i < n; ++i)
    if (!out.inlier[i]) out.outliers.push_back(i);
  return out;
}

void check_options(const CalibrationOptions& o, Eigen::Index n) {
  if (!is_ellipsoid_model(o.model))
    throw std::invalid_argument(std::string("calibrate fits diagonal, full or auto, not ") + to_string(o.model));
  if (o.field_magnitude_uT && o.field_magnitudes_uT.size() > 0)
    throw std::invalid_argument("a field magnitude and per-sample magnitudes are mutually exclusive");
  if (o.field_magnitudes_uT.size() > 0) {
    if (o.field_magnitudes_uT.size() != n)
      throw std::invalid_argument("per-sample magnitudes: " + std::to_string(o.field_magnitudes_uT.size()) +
                                  " values for " + std::to_string(n) + " samples");
    for (Eigen::Index i = 0; i < n; ++i)
      if (!(o.field_magnitudes_uT[i] > 0 && std::isfinite(o.field_magnitudes_uT[i])))
        throw CalibrationRefused("sample " + std::to_string(i) + " (0-based): the field magnitude " +
                                 fmt_g(o.field_magnitudes_uT[i]) + " µT is not a positive number");
  }
  if (o.field_magnitude_uT && !(*o.field_magnitude_uT > 0 && std::isfinite(*o.field_magnitude_uT)))
    throw std::invalid_argument("field magnitude must be a positive number of µT");
  if (o.noise_sigma_uT && !(*o.noise_sigma_uT > 0 && std::isfinite(*o.noise_sigma_uT)))
    throw std::invalid_argument("noise sigma must be a positive number of µT");
  if (o.min_coverage && !(*o.min_coverage >= 0 && std::isfinite(*o.min_coverage)))
    throw std::invalid_argument("minimum coverage must be a non-negative number");
}

// Everything a warning needs but the coverage is known before the hull is: computed while it runs.
void add_fit_warnings(CalibrationResult& r, const CalibrationOptions& o, const Eigen::VectorXd& res) {
  if (!o.robust) {
    const double sigma = mad_sigma(res);
    const Eigen::Index gross = (res.array().abs() > 6 * std::max(sigma, 1e-12)).count();
    if (gross > 0)
      r.warnings.push_back(std::to_string(gross) + " samples have residuals beyond 6 robust sigmas (" +
                           fmt_g(6 * sigma, 3) + " µT): gross outliers move this fit; consider --robust");
  }
  if (o.noise_sigma_uT && r.chi2_p && *r.chi2_p < 1e-3)
    r.warnings.push_back("residual RMS " + fmt_g(r.residual_rms_uT, 4) + " µT is not explained by the stated noise " +
                         fmt_g(*o.noise_sigma_uT, 4) + " µT (chi-square p = " + fmt_g(*r.chi2_p, 3) +
                         "): the model is inadequate or the noise is larger than stated");
  const double spread = r.semi_axes_uT.maxCoeff() / r.semi_axes_uT.minCoeff();
  if (spread > 2.0)
    r.warnings.push_back("the ellipsoid's semi-axes differ by a factor " + fmt_g(spread, 3) +
                         ": check the sensor's settings and the data's units");
}

}  // namespace

CalibrationResult calibrate(const Samples& raw, const CalibrationOptions& options) {
  check_options(options, raw.cols());
  const int parameters = options.model == Model::diagonal ? 6 : 9;
  const bool per_sample = options.field_magnitudes_uT.size() > 0;
  const Magnitude magnitude{options.field_magnitude_uT, per_sample ? &options.field_magnitudes_uT : nullptr};
  const bool known = magnitude.known();
  check_finite(raw);

  // Without screening the hull is of all samples: compute it on the raw samples, in parallel with everything
  // else (it is the longest single step at large N).
  std::future<double> raw_hull;
  if (options.compute_coverage && !options.robust && raw.cols() > parameters)
    raw_hull = std::async(std::launch::async, [&raw] { return hull_volume(raw); });
  check_count_and_shape(raw, parameters);

  Screened s;
  if (options.robust) {
    s = robust_fit(raw, options.model, magnitude, parameters);
  } else {
    s.selected = fit_model(raw, options.model, magnitude);
  }
  const Samples& used = options.robust ? s.used : raw;
  if (options.robust && options.compute_coverage)
    raw_hull = std::async(std::launch::async, [&used] { return hull_volume(used); });
  const Fit& fit = s.selected.fit;

  CalibrationResult r;
  r.model = options.model;
  r.fitted_model = s.selected.fitted_model;
  r.selection = s.selected.reason;
  r.known_magnitude = known;
  r.per_sample_magnitude = per_sample;
  r.iterations = fit.iterations;
  r.n_samples = static_cast<std::size_t>(raw.cols());
  r.n_used = static_cast<std::size_t>(used.cols());
  r.outliers = s.outliers;

  // The published fit already follows H0 = mean semi-axis; a refined free fit is brought to it.
  if (known || fit.unrefined_hu2019) {
    r.Kc = fit.Kc;
    r.bc = fit.bc;
    r.H0 = fit.H0;
  } else {
    const Scaled n = normalise_scale(fit.Kc, fit.bc, fit.H0);
    r.Kc = n.Kc;
    r.bc = n.bc;
    r.H0 = n.H0;
  }

  const Eigen::VectorXd& used_magnitudes = options.robust ? s.used_magnitudes : options.field_magnitudes_uT;
  // A refined fit's raw noise variance from its residuals, in its own gauge: the σ² of its covariance and of the
  // scale's second-order bias (calib/scale_bias.hpp), which is removed from it; the published diagonal fit stays
  // exactly as published.
  const Radius fit_radius = per_sample ? Radius(fit.H0, used_magnitudes) : Radius(fit.H0);
  const double fit_sigma2 =
      fit.unrefined_hu2019 ? 0.0 : raw_noise_variance(used, fit.Kc, fit.bc, fit_radius, parameter_count(fit.shape));
  if (!fit.unrefined_hu2019) {
    if (!known) {
      r.H0 /= 1.0 + scale_bias(r.Kc, fit_sigma2, r.H0 * r.H0);
    } else {
      const double mean_square =
          per_sample ? used_magnitudes.squaredNorm() / static_cast<double>(used.cols()) : r.H0 * r.H0;
      const double f = 1.0 + scale_bias(r.Kc, fit_sigma2, mean_square);
      r.Kc *= f;
      r.bc *= f;
    }
  }
  const Radius radius = per_sample ? Radius(r.H0, used_magnitudes) : Radius(r.H0);
  const Eigen::VectorXd res = residuals(used, r.Kc, r.bc, radius);
  r.residual_rms_uT = std::sqrt(res.squaredNorm() / static_cast<double>(res.size()));
  r.residual_max_uT = res.cwiseAbs().maxCoeff();

  const ParameterSigmas sig =
      fit.unrefined_hu2019
          ? hu2019_sigmas(*fit.algebraic_start, raw_noise_variance(used, r.Kc, r.bc, r.H0, parameters),
                          options.field_magnitude_uT)
          : geometric_sigmas(used, fit.shape, fit.Kc, fit.bc, fit_radius, known, fit_sigma2);
  r.sigma_Kc = sig.sigma_Kc;
  r.sigma_bc = sig.sigma_bc;
  r.sigma_H0 = sig.sigma_H0;

  r.predicted_noise_uT = options.noise_sigma_uT.value_or(r.residual_rms_uT);
  if (r.predicted_noise_uT > 0) {
    const PredictedSigmas p = predicted_sigmas(used, fit.shape, r.Kc, r.bc, known, r.predicted_noise_uT);
    r.predicted_sigma_offset_nT = p.offset_nT;
    r.predicted_sigma_scale_ppm = p.scale_ppm;
  }

  if (options.noise_sigma_uT) {
    const double n = static_cast<double>(used.cols());
    const double chi2 =
        n * r.residual_rms_uT * r.residual_rms_uT / (*options.noise_sigma_uT * *options.noise_sigma_uT);
    r.chi2_p = chi_square_upper_tail(chi2, n - parameters);
  }

  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(r.Kc, Eigen::EigenvaluesOnly);
  r.semi_axes_uT = (r.H0 * eig.eigenvalues().cwiseInverse()).reverse();
  r.centre_uT = -r.Kc.inverse() * r.bc;

  add_fit_warnings(r, options, res);

  if (raw_hull.valid()) {
    r.coverage = coverage_factor(raw_hull.get(), r.Kc, r.H0);
    if (options.min_coverage && *r.coverage < *options.min_coverage)
      throw CalibrationRefused("coverage " + fmt_g(*r.coverage, 4) + " is below the required minimum " +
                               fmt_g(*options.min_coverage, 4) + " (--min-coverage)");
    if (*r.coverage < 0.5)
      r.warnings.push_back("coverage " + fmt_g(*r.coverage, 3) +
                           " is low: the samples leave much of the sphere empty");
  }

  const bool finite = r.Kc.allFinite() && r.bc.allFinite() && std::isfinite(r.H0) && r.sigma_Kc.allFinite() &&
                      r.sigma_bc.allFinite() && std::isfinite(r.residual_rms_uT) &&
                      r.predicted_sigma_offset_nT.allFinite() && r.predicted_sigma_scale_ppm.allFinite() &&
                      (!r.coverage || std::isfinite(*r.coverage)) && (!r.chi2_p || std::isfinite(*r.chi2_p));
  if (!finite) throw CalibrationRefused("the fit produced non-finite values: the samples do not determine it");
  return r;
}

}  // namespace hh::calib
