// The known-magnitude fit against per-sample magnitudes. A cage's set points do not all have the same |B|:
// the supplies' current steps spread the commanded magnitudes by tens of nT, and one H0 for all of them turns
// that spread into a fixed error of the scale and cross terms. Here each sample is held to its own magnitude.
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "calib/calibrate.hpp"
#include "calib/chi_square.hpp"
#include "calib/errors.hpp"
#include "calib/geometric_fit.hpp"
#include "calib/numeric_format.hpp"
#include "calib/uncertainty.hpp"

namespace hh::calib {
namespace {

// Gauss–Newton normal equations of r = |Kc·x + bc| − Hᵢ (the Jacobian does not depend on Hᵢ).
NormalEquations normal_equations_per_sample(const Samples& raw, const Eigen::VectorXd& H, Shape shape,
                                            const Eigen::Matrix3d& Kc, const Eigen::Vector3d& bc) {
  const int P = parameter_count(shape);
  NormalEquations ne;
  Params j = Params::Zero();
  for (Eigen::Index i = 0; i < raw.cols(); ++i) {
    const Eigen::Vector3d x = raw.col(i);
    const Eigen::Vector3d h = Kc * x + bc;
    const double rho = h.norm();
    const Eigen::Vector3d n = rho > 0 ? Eigen::Vector3d(h / rho) : Eigen::Vector3d::Zero();
    if (shape == Shape::diagonal) {
      j.head<6>() << n.x() * x.x(), n.y() * x.y(), n.z() * x.z(), n.x(), n.y(), n.z();
    } else {
      j << n.x() * x.x(), n.y() * x.y(), n.z() * x.z(), n.x() * x.y() + n.y() * x.x(), n.x() * x.z() + n.z() * x.x(),
          n.y() * x.z() + n.z() * x.y(), n.x(), n.y(), n.z();
    }
    const double r = rho - H[i];
    ne.JtJ.topLeftCorner(P, P).noalias() += j.head(P) * j.head(P).transpose();
    ne.Jtr.head(P) += j.head(P) * r;
    ne.rss += r * r;
  }
  return ne;
}

struct Refined {
  Eigen::Matrix3d Kc;
  Eigen::Vector3d bc;
  NormalEquations ne;
  int iterations = 0;
};

// Levenberg–Marquardt with Marquardt's diagonal scaling, to the rounding level of the RSS.
Refined refine(const Samples& raw, const Eigen::VectorXd& H, Shape shape, const Eigen::Matrix3d& Kc0,
               const Eigen::Vector3d& bc0) {
  const int P = parameter_count(shape);
  Params p = pack(shape, Kc0, bc0);
  Refined out;
  unpack(shape, p, out.Kc, out.bc);
  out.ne = normal_equations_per_sample(raw, H, shape, out.Kc, out.bc);
  double lambda = 1e-4;
  for (int it = 0; it < 100; ++it) {
    const Eigen::MatrixXd a = out.ne.JtJ.topLeftCorner(P, P);
    const Eigen::VectorXd g = out.ne.Jtr.head(P);
    const double decrement = g.dot(a.ldlt().solve(g));
    if (!(decrement > 1e-14 * out.ne.rss) || !(out.ne.rss > 0)) break;
    bool accepted = false;
    for (int attempt = 0; attempt < 12 && !accepted; ++attempt) {
      Eigen::MatrixXd damped = a;
      damped.diagonal() *= 1.0 + lambda;
      const Eigen::VectorXd step = damped.ldlt().solve(-g);
      Params trial = p;
      trial.head(P) += step;
      Eigen::Matrix3d Kc;
      Eigen::Vector3d bc;
      unpack(shape, trial, Kc, bc);
      NormalEquations ne = normal_equations_per_sample(raw, H, shape, Kc, bc);
      if (step.allFinite() && std::isfinite(ne.rss) && ne.rss <= out.ne.rss) {
        p = trial;
        out.Kc = Kc;
        out.bc = bc;
        out.ne = ne;
        lambda = std::max(lambda / 10, 1e-12);
        accepted = true;
      } else {
        lambda *= 10;
      }
    }
    ++out.iterations;
    if (!accepted) break;
  }
  return out;
}

}  // namespace

CalibrationResult calibrate(const Samples& raw, const Eigen::VectorXd& magnitudes_uT,
                            const CalibrationOptions& options) {
  if (magnitudes_uT.size() != raw.cols())
    throw std::invalid_argument("per-sample magnitudes: " + std::to_string(magnitudes_uT.size()) + " values for " +
                                std::to_string(raw.cols()) + " samples");
  for (Eigen::Index i = 0; i < magnitudes_uT.size(); ++i)
    if (!(std::isfinite(magnitudes_uT[i]) && magnitudes_uT[i] > 0))
      throw std::invalid_argument("per-sample magnitude " + std::to_string(i) +
                                  " must be a positive number of µT, got " + fmt_g(magnitudes_uT[i], 6));
  if (options.field_magnitude_uT)
    throw std::invalid_argument("give either one field magnitude or per-sample magnitudes, not both");
  if (options.robust) throw std::invalid_argument("the per-sample-magnitude fit has no robust screening");

  // The single-magnitude fit at the mean magnitude is the start (and decides auto's shape); its adequacy
  // figures are recomputed below against the per-sample magnitudes.
  CalibrationOptions start_options = options;
  start_options.field_magnitude_uT = magnitudes_uT.mean();
  start_options.noise_sigma_uT.reset();
  CalibrationResult r = calibrate(raw, start_options);
  const Shape shape = r.fitted_model == Model::diagonal ? Shape::diagonal : Shape::symmetric;
  const int P = parameter_count(shape);
  const Refined f = refine(raw, magnitudes_uT, shape, r.Kc, r.bc);
  if (!f.Kc.allFinite() || !f.bc.allFinite())
    throw CalibrationRefused("the per-sample-magnitude refinement diverged: the samples do not determine it");

  r.Kc = f.Kc;
  r.bc = f.bc;
  r.H0 = magnitudes_uT.mean();
  r.iterations += f.iterations;
  Eigen::VectorXd res(raw.cols());
  for (Eigen::Index i = 0; i < raw.cols(); ++i) res[i] = (r.Kc * raw.col(i) + r.bc).norm() - magnitudes_uT[i];
  const double n = static_cast<double>(raw.cols());
  r.residual_rms_uT = std::sqrt(res.squaredNorm() / n);
  r.residual_max_uT = res.cwiseAbs().maxCoeff();

  // Covariance σ²(JᵀJ)⁻¹(Σ wᵢJᵢᵀJᵢ)(JᵀJ)⁻¹ with σ² = RSS/Σwᵢ · N/(N − P), as for the single-magnitude fit.
  const NoiseWeights nw = noise_weights(raw, shape, r.Kc, r.bc);
  const Eigen::MatrixXd jtj = f.ne.JtJ.topLeftCorner(P, P);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(jtj);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || !(ldlt.rcond() > 1e-15))
    throw CalibrationRefused("the samples do not determine the per-sample-magnitude calibration (JᵀJ singular)");
  const Eigen::MatrixXd inv = ldlt.solve(Eigen::MatrixXd::Identity(P, P));
  const double sigma2 = nw.sum_w > 0 ? f.ne.rss / nw.sum_w * n / (n - P) : 0.0;
  const Eigen::VectorXd sd = (sigma2 * inv * nw.JtWJ.topLeftCorner(P, P) * inv).diagonal().cwiseMax(0.0).cwiseSqrt();
  r.sigma_Kc.setZero();
  r.sigma_Kc.diagonal() = sd.head<3>();
  if (shape == Shape::symmetric) {
    r.sigma_Kc(0, 1) = r.sigma_Kc(1, 0) = sd[3];
    r.sigma_Kc(0, 2) = r.sigma_Kc(2, 0) = sd[4];
    r.sigma_Kc(1, 2) = r.sigma_Kc(2, 1) = sd[5];
  }
  r.sigma_bc = sd.tail<3>();
  r.sigma_H0 = 0;

  r.predicted_noise_uT = options.noise_sigma_uT.value_or(r.residual_rms_uT);
  if (r.predicted_noise_uT > 0) {
    const PredictedSigmas ps = predicted_sigmas(raw, shape, r.Kc, r.bc, true, r.predicted_noise_uT);
    r.predicted_sigma_offset_nT = ps.offset_nT;
    r.predicted_sigma_scale_ppm = ps.scale_ppm;
  }
  r.chi2_p.reset();
  r.warnings.clear();
  if (options.noise_sigma_uT) {
    const double chi2 = res.squaredNorm() / (*options.noise_sigma_uT * *options.noise_sigma_uT);
    r.chi2_p = chi_square_upper_tail(chi2, n - P);
    if (*r.chi2_p < 1e-3)
      r.warnings.push_back("residual RMS " + fmt_g(r.residual_rms_uT, 4) +
                           " µT is not explained by the stated noise " + fmt_g(*options.noise_sigma_uT, 4) +
                           " µT (chi-square p = " + fmt_g(*r.chi2_p, 3) + ")");
  }
  if (r.coverage && *r.coverage < 0.5)
    r.warnings.push_back("coverage " + fmt_g(*r.coverage, 3) + " is low: the samples leave much of the sphere empty");
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(r.Kc, Eigen::EigenvaluesOnly);
  r.semi_axes_uT = (r.H0 * eig.eigenvalues().cwiseInverse()).reverse();
  r.centre_uT = -r.Kc.inverse() * r.bc;
  if (!(r.sigma_Kc.allFinite() && r.sigma_bc.allFinite() && std::isfinite(r.residual_rms_uT)))
    throw CalibrationRefused("the per-sample-magnitude fit produced non-finite values");
  return r;
}

}  // namespace hh::calib
