// SPDX-License-Identifier: MIT
#include "cage/scalar_characterization.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>

#include <Eigen/Dense>
#include <fmt/format.h>

#include "cage/characterization.hpp"
#include "cage/current_plan.hpp"
#include "calib/chi_square.hpp"
#include "common/errors.hpp"

namespace hh::cage {
namespace {

constexpr double pi = 3.14159265358979323846;
constexpr double arcsec_per_rad = 180.0 * 3600.0 / pi;
constexpr std::array<std::array<int, 2>, 3> pairs = {{{0, 1}, {0, 2}, {1, 2}}};

using Params = Eigen::Matrix<double, 10, 1>;  // G00, G11, G22, G01, G02, G12, h0, h1, h2, a

Eigen::Matrix3d gram_of(const Params& p) {
  Eigen::Matrix3d g;
  g << p(0), p(3), p(4), p(3), p(1), p(5), p(4), p(5), p(2);
  return g;
}

CoilGeometry geometry_of_gram(const Eigen::Matrix3d& g) {
  CoilGeometry out;
  for (int j = 0; j < 3; ++j) out.coil_constant_uT_per_A(j) = std::sqrt(g(j, j));
  for (std::size_t q = 0; q < 3; ++q) {
    const int a = pairs[q][0];
    const int b = pairs[q][1];
    const double cosine = g(a, b) / (out.coil_constant_uT_per_A(a) * out.coil_constant_uT_per_A(b));
    out.orthogonality_rad(static_cast<Eigen::Index>(q)) = -std::asin(std::clamp(cosine, -1.0, 1.0));
  }
  return out;
}

Eigen::Matrix<double, 6, 1> geometry_vector(const CoilGeometry& g) {
  Eigen::Matrix<double, 6, 1> v;
  v << g.coil_constant_uT_per_A, g.orthogonality_rad;
  return v;
}

// C with CᵀC = G nearest the configured matrix (orthogonal Procrustes on the symmetric root), and A = C⁻ᵀ·h.
Eigen::Matrix<double, 12, 1> model_of(const Params& p, const Eigen::Matrix3d& configured) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(gram_of(p));
  const Eigen::Matrix3d root =
      eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() * eig.eigenvectors().transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(configured * root, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  const Eigen::Matrix3d c = svd.matrixU() * d * svd.matrixV().transpose() * root;
  const Eigen::Vector3d ambient = c.transpose().fullPivLu().solve(p.segment<3>(6));
  Eigen::Matrix<double, 12, 1> out;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) out(3 * r + k) = c(r, k);
  out.tail<3>() = ambient;
  return out;
}

// Central differences of f at x (steps relative to each coordinate's size).
template <int N, int M>
Eigen::Matrix<double, M, N> numeric_jacobian(
    const std::function<Eigen::Matrix<double, M, 1>(const Eigen::Matrix<double, N, 1>&)>& f,
    const Eigen::Matrix<double, N, 1>& x) {
  Eigen::Matrix<double, M, N> j;
  for (int i = 0; i < N; ++i) {
    const double h = 1e-6 * std::max(1.0, std::abs(x(i)));
    Eigen::Matrix<double, N, 1> up = x, down = x;
    up(i) += h;
    down(i) -= h;
    j.col(i) = (f(up) - f(down)) / (2 * h);
  }
  return j;
}

Eigen::Matrix<double, 9, 1> vec_of(const Eigen::Matrix3d& c) {
  Eigen::Matrix<double, 9, 1> v;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) v(3 * r + k) = c(r, k);
  return v;
}

Eigen::Matrix3d matrix_of(const Eigen::Matrix<double, 9, 1>& v) {
  Eigen::Matrix3d c;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) c(r, k) = v(3 * r + k);
  return c;
}

}  // namespace

CoilGeometry coil_geometry(const Eigen::Matrix3d& coil_matrix_uT_per_A) {
  return geometry_of_gram(coil_matrix_uT_per_A.transpose() * coil_matrix_uT_per_A);
}

ScalarCoilFit fit_scalar_coil_model(const std::vector<ScalarPoint>& points,
                                    const Eigen::Matrix3d& configured_matrix_uT_per_A) {
  const auto n = static_cast<Eigen::Index>(points.size());
  if (n < 11)
    throw InputError(
        fmt::format("scalar characterisation: {} points cannot determine the 10 parameters of |B|² "
                    "(at least 11)",
                    n));
  Eigen::MatrixXd a(n, 10);
  Eigen::VectorXd y(n);
  for (Eigen::Index r = 0; r < n; ++r) {
    const auto& pt = points[static_cast<std::size_t>(r)];
    if (!(pt.sigma_uT > 0) || !std::isfinite(pt.magnitude_uT))
      throw InputError(fmt::format("scalar characterisation: point {} has |B| = {} µT with σ = {} µT (σ must be > 0)",
                                   r + 1, pt.magnitude_uT, pt.sigma_uT));
    const Eigen::Vector3d& i = pt.currents_A;
    // σ(|B|²) = 2·|B|·σ(|B|); weighting each row by its inverse.
    const double w = 1.0 / (2.0 * std::max(pt.magnitude_uT, 1e-3) * pt.sigma_uT);
    a.row(r) << i(0) * i(0), i(1) * i(1), i(2) * i(2), 2 * i(0) * i(1), 2 * i(0) * i(2), 2 * i(1) * i(2), 2 * i(0),
        2 * i(1), 2 * i(2), 1.0;
    a.row(r) *= w;
    y(r) = pt.magnitude_uT * pt.magnitude_uT * w;
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (qr.rank() < 10)
    throw InputError(
        "scalar characterisation: the points do not determine the coil geometry (too few directions "
        "or magnitudes: every axis and every pair of axes must be driven, at more than one |B|)");
  const Params p = qr.solve(y);
  const Eigen::Matrix3d g = gram_of(p);
  if (Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(g).eigenvalues().minCoeff() <= 0)
    throw InputError(
        "scalar characterisation: the fitted CᵀC is not positive definite (the |B| readings do not "
        "fit a coil model)");

  ScalarCoilFit fit;
  fit.points = static_cast<int>(n);
  fit.dof = static_cast<int>(n - 10);
  const Eigen::VectorXd whitened = y - a * p;
  fit.chi2 = whitened.squaredNorm();
  fit.chi2_p = fit.dof > 0 ? calib::gamma_q(fit.dof / 2.0, fit.chi2 / 2.0) : 1.0;
  fit.scale_applied = fit.dof > 0 ? std::max(1.0, fit.chi2 / fit.dof) : 1.0;
  double ss = 0;
  for (Eigen::Index r = 0; r < n; ++r) {
    const auto& pt = points[static_cast<std::size_t>(r)];
    const Eigen::Vector3d& i = pt.currents_A;
    const double model2 = i.dot(g * i) + 2 * p.segment<3>(6).dot(i) + p(9);
    ss += std::pow(std::sqrt(std::max(model2, 0.0)) - pt.magnitude_uT, 2);
  }
  fit.residual_rms_nT = 1e3 * std::sqrt(ss / static_cast<double>(n));
  const Eigen::Matrix<double, 10, 10> cov = (a.transpose() * a).inverse() * fit.scale_applied;

  fit.geometry = geometry_of_gram(g);
  const std::function<Eigen::Matrix<double, 6, 1>(const Params&)> geometry = [](const Params& q) {
    return geometry_vector(geometry_of_gram(gram_of(q)));
  };
  const Eigen::Matrix<double, 6, 10> jg = numeric_jacobian<10, 6>(geometry, p);
  fit.geometry_covariance = jg * cov * jg.transpose();
  fit.coil_constant_sigma_uT_per_A = fit.geometry_covariance.diagonal().head<3>().cwiseSqrt();
  fit.orthogonality_sigma_rad = fit.geometry_covariance.diagonal().tail<3>().cwiseSqrt();

  const std::function<Eigen::Matrix<double, 12, 1>(const Params&)> model = [&](const Params& q) {
    return model_of(q, configured_matrix_uT_per_A);
  };
  const Eigen::Matrix<double, 12, 1> m = model(p);
  fit.matrix_uT_per_A = matrix_of(m.head<9>());
  fit.ambient_uT = m.tail<3>();
  const Eigen::Matrix<double, 12, 10> jm = numeric_jacobian<10, 12>(model, p);
  fit.model_covariance = jm * cov * jm.transpose();
  return fit;
}

std::vector<Eigen::Vector3d> scalar_characterization_design(const CageConfig& config, double current_fraction,
                                                            double field_fraction) {
  CharacterizationOptions options;
  options.current_fraction = current_fraction;
  options.field_fraction = field_fraction;
  std::vector<Eigen::Vector3d> design = characterization_design(config, options);
  // Each axis's two levels, as the single-axis points drive them.
  std::array<std::vector<double>, 3> levels;
  for (const auto& i : design)
    for (int k = 0; k < 3; ++k)
      if (i(k) != 0 && (i.array() != 0).count() == 1) levels[static_cast<std::size_t>(k)].push_back(i(k));
  const double shrink = std::sqrt(2.0 / 3.0);  // a pair's field spread over three axes
  for (const double x : levels[0])
    for (const double y : levels[1])
      for (const double z : levels[2]) {
        Eigen::Vector3d i(x, y, z);
        for (int k = 0; k < 3; ++k)
          i(k) = quantise_current(config.axes[static_cast<std::size_t>(k)].profile, i(k) * shrink);
        design.push_back(i);
      }
  return design;
}

std::vector<ScalarPoint> run_scalar_characterization(Cage& cage, ScalarSampler& reference, int samples_per_point,
                                                     double current_fraction, const ScalarProgress& progress) {
  if (samples_per_point < 2)
    throw InputError(fmt::format("scalar characterisation: {} samples per point (at least 2)", samples_per_point));
  const auto design = scalar_characterization_design(cage.config(), current_fraction);
  for (const auto& currents : design) (void)plan_currents(cage.config(), currents);  // all checked before energising
  std::vector<ScalarPoint> points;
  for (const auto& currents : design) {
    const FieldResult r = cage.apply_currents(currents);
    if (reference.discard_pending) reference.discard_pending();
    if (reference.expect_uT) reference.expect_uT(r.predicted_field_uT.norm());
    double sum = 0;
    double sum2 = 0;
    for (int s = 0; s < samples_per_point; ++s) {
      const double v = reference.read_uT();
      sum += v;
      sum2 += v * v;
    }
    const double n = samples_per_point;
    ScalarPoint pt;
    pt.currents_A = r.currents_A;
    pt.magnitude_uT = sum / n;
    const double scatter = std::sqrt(std::max(0.0, (sum2 - sum * sum / n) / (n - 1)));
    pt.sigma_uT = std::max(reference.sigma_uT, scatter) / std::sqrt(n);
    points.push_back(pt);
    if (progress) progress(points.size(), design.size(), pt);
  }
  cage.de_energise();
  return points;
}

CageUncertainty scalar_characterized_uncertainty(const ScalarCoilFit& fit,
                                                 const std::optional<CageUncertainty>& previous, std::string source) {
  return characterized_uncertainty(fit.model_covariance, previous, std::move(source));
}

CageConsistency check_cage_consistency(const CageConfig& config, const std::vector<ScalarObservation>& observations,
                                       double alpha, double reference_scale_sigma) {
  const Eigen::Matrix3d& c = config.coil_matrix_uT_per_A;
  const auto& stated = config.uncertainty;
  std::vector<ScalarPoint> points;
  points.reserve(observations.size());
  for (const auto& o : observations) {
    ScalarPoint p;
    p.currents_A = o.currents_A ? *o.currents_A : plan_field(config, o.commanded_field_uT).quantised_currents_A;
    p.magnitude_uT = o.reference_magnitude_uT;
    // The supplies' offsets are common to every point, not a scatter: they enter the combined covariance below.
    p.sigma_uT = o.reference_sigma_uT;
    points.push_back(p);
  }
  CageConsistency out;
  out.fit = fit_scalar_coil_model(points, c);
  out.uncertainty_stated = stated.has_value();

  const CoilGeometry configured = coil_geometry(c);
  // Errors in ppm (coil constants, relative to the configured ones) and arcsec.
  Eigen::Matrix<double, 6, 6> to_units = Eigen::Matrix<double, 6, 6>::Zero();
  for (int j = 0; j < 3; ++j) to_units(j, j) = 1e6 / configured.coil_constant_uT_per_A(j);
  for (int q = 3; q < 6; ++q) to_units(q, q) = arcsec_per_rad;
  const Eigen::Matrix<double, 6, 1> delta =
      to_units * (geometry_vector(out.fit.geometry) - geometry_vector(configured));
  Eigen::Matrix<double, 6, 6> cov = to_units * out.fit.geometry_covariance * to_units;
  if (stated) {
    const std::function<Eigen::Matrix<double, 6, 1>(const Eigen::Matrix<double, 9, 1>&)> geometry =
        [](const Eigen::Matrix<double, 9, 1>& v) { return geometry_vector(coil_geometry(matrix_of(v))); };
    const Eigen::Matrix<double, 6, 9> j = numeric_jacobian<9, 6>(geometry, vec_of(c));
    Eigen::Matrix<double, 6, 6> cage = j * stated->coil_matrix_covariance() * j.transpose();
    // A supply's gain error scales its axis's coil constant as the field sees it.
    for (int k = 0; k < 3; ++k)
      cage(k, k) += std::pow(configured.coil_constant_uT_per_A(k) * stated->current_gain_sigma_relative(k), 2);
    // A supply's offset o is common to every point: I_true = I + o·s, s = sign(I) behind polarity relays (the
    // supply is unipolar), else 1. Following the sign, it reads as a coil-constant error of about o/|I|, which
    // no per-point scatter can describe; carried through the fit by refitting with each offset shifted.
    for (int k = 0; k < 3; ++k) {
      const double sigma = stated->current_offset_sigma_A(k);
      if (!(sigma > 0)) continue;
      const bool relays = config.axes[static_cast<std::size_t>(k)].polarity == PolarityMethod::relay;
      auto shifted = [&](double d) {
        std::vector<ScalarPoint> moved = points;
        for (auto& q : moved)
          q.currents_A(k) += d * (relays ? (q.currents_A(k) < 0 ? -1.0 : q.currents_A(k) > 0) : 1.0);
        return geometry_vector(fit_scalar_coil_model(moved, c).geometry);
      };
      const Eigen::Matrix<double, 6, 1> dg = (shifted(sigma) - shifted(-sigma)) / 2;
      cage += dg * dg.transpose();
    }
    // The negative polarity's own offset p (I_true = I + p where I < 0): it does not follow the sign, so it does
    // not cancel between the polarities; carried the same way, by refits with p shifted by ±σ.
    for (int k = 0; k < 3; ++k) {
      const double sigma = stated->current_polarity_offset_sigma_A(k);
      if (!(sigma > 0)) continue;
      auto shifted = [&](double d) {
        std::vector<ScalarPoint> moved = points;
        for (auto& q : moved)
          if (q.currents_A(k) < 0) q.currents_A(k) += d;
        return geometry_vector(fit_scalar_coil_model(moved, c).geometry);
      };
      const Eigen::Matrix<double, 6, 1> dg = (shifted(sigma) - shifted(-sigma)) / 2;
      cage += dg * dg.transpose();
    }
    cov += to_units * cage * to_units;
  }
  // The reference's scale error moves every implied coil constant by the same relative amount.
  cov.topLeftCorner<3, 3>().array() += std::pow(1e6 * reference_scale_sigma, 2);
  out.coil_constant_error_ppm = delta.head<3>();
  out.orthogonality_error_arcsec = delta.tail<3>();
  out.coil_constant_sigma_ppm = cov.diagonal().head<3>().cwiseSqrt();
  out.orthogonality_sigma_arcsec = cov.diagonal().tail<3>().cwiseSqrt();
  out.chi2 = delta.dot(cov.ldlt().solve(delta));
  out.chi2_p = calib::gamma_q(out.dof / 2.0, out.chi2 / 2.0);
  out.consistent = out.chi2_p >= alpha;
  out.basis = stated ? fmt::format(
                           "the scalar reference's |B| at {} set points against the cage's stated uncertainty ({}), "
                           "chi-square test at p >= {}",
                           out.fit.points, stated->source, alpha)
                     : fmt::format(
                           "the cage states no uncertainty: its configured coil matrix was taken as exact and judged "
                           "against the scalar reference's |B| at {} set points alone (chi-square test at p >= {})",
                           out.fit.points, alpha);
  return out;
}

}  // namespace hh::cage
