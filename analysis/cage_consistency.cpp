// SPDX-License-Identifier: MIT
#include "analysis/cage_consistency.hpp"

#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <fmt/format.h>

#include "analysis/calibrations.hpp"
#include "cage/cage_config.hpp"
#include "cage/scalar_characterization.hpp"
#include "calib/central_difference.hpp"
#include "calib/chi_square.hpp"
#include "calib/joint_fit.hpp"
#include "common/errors.hpp"
#include "common/toml_config.hpp"
#include "metrology/budget.hpp"

namespace hh::analysis {
namespace {

double meta_number(const RunRecord& run, std::string_view key) {
  const auto text = run.meta_value(key);
  if (!text || text->empty()) return 0;
  try {
    return std::stod(*text);
  } catch (const std::exception&) {
    throw InputError(
        fmt::format("{}: run_meta '{}': not a number: '{}'", (run.dir / "run.sqlite").string(), key, *text));
  }
}

Eigen::Vector3d commanded_of(const store::SetpointRecord& p, const CageContext& ctx) {
  const auto over = ctx.commanded.find(p.index);
  return over != ctx.commanded.end() ? over->second : p.commanded_uT;
}

CageConsistencyResult result_of(const cage::CageConsistency& c, double alpha) {
  CageConsistencyResult r;
  r.coil_constant_error_ppm = c.coil_constant_error_ppm;
  r.coil_constant_sigma_ppm = c.coil_constant_sigma_ppm;
  r.orthogonality_error_arcsec = c.orthogonality_error_arcsec;
  r.orthogonality_sigma_arcsec = c.orthogonality_sigma_arcsec;
  r.chi2 = c.chi2;
  r.dof = c.dof;
  r.chi2_p = c.chi2_p;
  r.alpha = alpha;
  r.consistent = c.consistent;
  r.uncertainty_stated = c.uncertainty_stated;
  r.basis = c.basis;
  r.setpoints = c.fit.points;
  r.fit_residual_rms_nT = c.fit.residual_rms_nT;
  r.fit_chi2_per_dof = c.fit.dof > 0 ? c.fit.chi2 / c.fit.dof : 0;
  return r;
}

constexpr const char* kAxisName[] = {"x", "y", "z"};
constexpr const char* kPairName[] = {"(x, y)", "(x, z)", "(y, z)"};

// z of the Bonferroni-corrected two-sided limit for `tests` tests at `alpha` (bisection on the normal tail).
double bonferroni_z(double alpha, int tests) {
  const double target = alpha / tests;
  double lo = 0, hi = 10;
  for (int i = 0; i < 60; ++i) {
    const double z = 0.5 * (lo + hi);
    (std::erfc(z / std::sqrt(2.0)) > target ? lo : hi) = z;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

CageConsistencyResult joint_consistency(const JointCageAnalysis& j, const CageContext& ctx,
                                        const std::string& cage_name, double reference_scale_sigma, double alpha) {
  CageConsistencyResult r;
  r.method = CageConsistencyResult::Method::joint;
  r.alpha = alpha;
  r.setpoints = j.setpoints;
  r.fit_chi2_per_dof = j.chi2_per_dof;
  r.fit_residual_rms_nT = 1e3 * std::sqrt(j.reference_noise.per_dwell_uT * j.reference_noise.per_dwell_uT +
                                          j.reference_noise.drift_uT * j.reference_noise.drift_uT +
                                          j.reference_noise.white_mean_uT * j.reference_noise.white_mean_uT);
  r.measured_coil_constant_uT_per_A = j.coil_constant_uT_per_A;
  r.measured_coil_constant_sigma_uT_per_A = j.coil_constant_sigma_uT_per_A;
  r.measured_orthogonality_arcsec = j.orthogonality_arcsec;
  r.measured_orthogonality_sigma_arcsec = j.orthogonality_sigma_arcsec;
  Eigen::Matrix<double, 6, 1> delta;
  delta << j.coil_constant_error_ppm, j.orthogonality_error_arcsec;
  Eigen::Matrix<double, 6, 6> cov = j.shape_covariance;
  const Eigen::Matrix3d& C = ctx.cage->coil_uT_per_A;
  const calib::CoilShape configured = calib::coil_shape(C);
  const auto& stated = ctx.cage->uncertainty;
  r.uncertainty_stated = stated.has_value();
  if (stated) {
    // The statement's coil-matrix covariance carried to the constants (ppm) and angles (arcsec).
    auto shape = [&](const Eigen::Matrix<double, 9, 1>& v) {
      Eigen::Matrix3d m;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) m(a, b) = v(3 * a + b);
      const calib::CoilShape s = calib::coil_shape(m);
      Eigen::Matrix<double, 6, 1> out;
      out << 1e6 * s.coil_constant_uT_per_A.cwiseQuotient(configured.coil_constant_uT_per_A), s.orthogonality_arcsec;
      return out;
    };
    Eigen::Matrix<double, 9, 1> vc;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) vc(3 * a + b) = C(a, b);
    const Eigen::MatrixXd J = calib::central_jacobian(shape, vc, 1e-7, 1.0);
    cov += J * metrology::coil_covariance_per_element(stated->matrix_sigma_uT_per_A) * J.transpose();
    for (int k = 0; k < 3; ++k) cov(k, k) += std::pow(1e6 * stated->current_gain_sigma_relative(k), 2);
  }
  cov.topLeftCorner<3, 3>().array() += std::pow(1e6 * reference_scale_sigma, 2);
  r.coil_constant_error_ppm = delta.head<3>();
  r.orthogonality_error_arcsec = delta.tail<3>();
  r.coil_constant_sigma_ppm = cov.diagonal().head<3>().cwiseSqrt();
  r.orthogonality_sigma_arcsec = cov.diagonal().tail<3>().cwiseSqrt();
  r.chi2 = delta.dot(cov.ldlt().solve(delta));
  r.dof = 6;
  r.chi2_p = calib::chi_square_upper_tail(r.chi2, r.dof);
  r.consistent = r.chi2_p >= alpha;
  const std::string who = cage_name.empty() ? "the cage" : "the cage '" + cage_name + "'";
  r.basis = fmt::format(
      "{}'s coil constants and axis angles as the joint fit of the cage and its sensors measured them against the "
      "scalar reference at {} set points, compared with the configured ones against the fit's own σ{}; "
      "chi-square test at p >= {}",
      who, j.setpoints,
      stated ? " and the cage's stated uncertainty (" + stated->source + ")"
             : " alone (the cage states no uncertainty: its configured matrix taken as exact)",
      alpha);
  if (!r.consistent) {
    const double limit = bonferroni_z(alpha, 6);
    int largest = 0;
    double largest_z = 0;
    for (int k = 0; k < 6; ++k) {
      const double z = delta(k) / std::sqrt(cov(k, k));
      if (std::abs(z) > largest_z) {
        largest_z = std::abs(z);
        largest = k;
      }
    }
    auto describe = [&](int k) {
      const double z = delta(k) / std::sqrt(cov(k, k));
      return k < 3 ? fmt::format(
                         "the {} coil constant is {:+.0f} ppm off the configured one (σ {:.0f} ppm, {:+.1f}σ): "
                         "measured {:.5f} ± {:.5f} µT/A, configured {:.5f}",
                         kAxisName[k], delta(k), std::sqrt(cov(k, k)), z, j.coil_constant_uT_per_A(k),
                         j.coil_constant_sigma_uT_per_A(k), configured.coil_constant_uT_per_A(k))
                   : fmt::format(
                         "the angle of the coil pair {} is {:+.1f} arcsec off the configured one (σ {:.1f}, "
                         "{:+.1f}σ): measured {:+.1f} ± {:.1f} arcsec from 90°, configured {:+.1f}",
                         kPairName[k - 3], delta(k), std::sqrt(cov(k, k)), z, j.orthogonality_arcsec(k - 3),
                         j.orthogonality_sigma_arcsec(k - 3), configured.orthogonality_arcsec(k - 3));
    };
    for (int k = 0; k < 6; ++k)
      if (std::abs(delta(k) / std::sqrt(cov(k, k))) > limit) r.findings.push_back(describe(k));
    if (r.findings.empty()) r.findings.push_back(describe(largest) + " (the largest of several smaller departures)");
  }
  return r;
}

std::optional<ReferenceAnalysis> analyse_reference(const RunRecord& run, const CageContext& ctx,
                                                   std::vector<std::string>& warnings) {
  if (run.reference.empty()) return std::nullopt;
  namespace key = store::meta_key;
  ReferenceAnalysis out;
  out.instrument = run.meta_value(key::reference_name).value_or("scalar reference");
  out.connection = run.meta_value(key::reference_connection).value_or("");
  out.stated_sigma_uT = meta_number(run, key::reference_stated_sigma_uT);
  out.scale_sigma = meta_number(run, key::reference_scale_sigma);

  std::vector<cage::ScalarObservation> observations;
  std::vector<double> commanded_minus_reference;
  for (const auto& [index, r] : run.reference) {
    const store::SetpointRecord* p = run.setpoint(index);
    if (!p) continue;
    cage::ScalarObservation o;
    o.commanded_field_uT = commanded_of(*p, ctx);
    const auto current = ctx.current_A.find(index);
    o.currents_A = current != ctx.current_A.end() ? current->second : p->current_A;
    o.reference_magnitude_uT = r.magnitude_uT;
    o.reference_sigma_uT = r.sigma_uT;
    observations.push_back(o);
    commanded_minus_reference.push_back(o.commanded_field_uT.norm() - r.magnitude_uT);
  }
  out.setpoints = observations.size();
  out.commanded_minus_reference_uT = error_stats(commanded_minus_reference);

  const auto text = run.meta_value(key::cage_text);
  if (!text) {
    out.consistency_refusal = "the run recorded no cage configuration";
  } else {
    try {
      cage::CageConfig config =
          cage::parse_cage_config(TomlDocument::parse(*text, run.meta_value(key::cage_path).value_or("cage_text")));
      out.cage_name = config.name;
      if (!config.given_ambient_uT) {
        // `ambient = "model"`: the field the run computed, as its coils-off set points recorded it.
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        int n = 0;
        for (const auto& p : run.setpoints) {
          sum += p.commanded_uT - config.coil_matrix_uT_per_A * p.current_A;
          ++n;
        }
        config.model_ambient_uT = n ? Eigen::Vector3d(sum / n) : Eigen::Vector3d::Zero();
      }
      out.consistency =
          result_of(cage::check_cage_consistency(config, observations, kCageConsistencyAlpha, out.scale_sigma),
                    kCageConsistencyAlpha);
    } catch (const InputError& e) {
      out.consistency_refusal = e.what();
    }
  }
  if (!out.consistency)
    warnings.push_back("the cage could not be checked against the scalar reference: " + out.consistency_refusal);
  else if (out.consistency->fit_chi2_per_dof > 4)
    warnings.push_back(fmt::format(
        "the scalar reference's |B| scatters {:.1f} times its stated variance about the fitted coil model "
        "(ambient drift or pickup?): the cage check's σ were widened by that factor",
        out.consistency->fit_chi2_per_dof));
  return out;
}

Check cage_consistency_check(const ReferenceAnalysis& r, Model model) {
  Check c;
  c.name = CheckName::cage_consistency;
  c.model = model;
  c.threshold = kCageConsistencyAlpha;
  c.lower_is_better = false;
  const std::string cage = r.cage_name.empty() ? "the cage" : "the cage '" + r.cage_name + "'";
  if (!r.consistency) {
    c.value = std::numeric_limits<double>::quiet_NaN();
    c.pass = false;
    c.detail = fmt::format("{} could not be checked against the scalar reference: {}", cage, r.consistency_refusal);
    return c;
  }
  const CageConsistencyResult& k = *r.consistency;
  c.value = k.chi2_p;
  c.threshold = k.alpha;
  c.pass = k.consistent;
  if (k.method == CageConsistencyResult::Method::joint) {
    c.detail = fmt::format(
        "{} is {} with the scalar reference (cage and sensors fitted together): coil constants "
        "{:+.0f}, {:+.0f}, {:+.0f} ppm (σ {:.0f}, {:.0f}, {:.0f}), orthogonality {:+.1f}, {:+.1f}, "
        "{:+.1f} arcsec (σ {:.1f}, {:.1f}, {:.1f}), chi-square {:.1f} for {} dof, p = {:.3g}",
        cage, k.consistent ? "consistent" : "inconsistent", k.coil_constant_error_ppm(0),
        k.coil_constant_error_ppm(1), k.coil_constant_error_ppm(2), k.coil_constant_sigma_ppm(0),
        k.coil_constant_sigma_ppm(1), k.coil_constant_sigma_ppm(2), k.orthogonality_error_arcsec(0),
        k.orthogonality_error_arcsec(1), k.orthogonality_error_arcsec(2), k.orthogonality_sigma_arcsec(0),
        k.orthogonality_sigma_arcsec(1), k.orthogonality_sigma_arcsec(2), k.chi2, k.dof, k.chi2_p);
    for (const auto& f : k.findings) c.detail += "; " + f;
    return c;
  }
  c.detail = fmt::format(
      "{} is {} with the scalar reference: coil constants {:+.0f}, {:+.0f}, {:+.0f} ppm (σ {:.0f}, {:.0f}, {:.0f}), "
      "orthogonality {:+.1f}, {:+.1f}, {:+.1f} arcsec (σ {:.1f}, {:.1f}, {:.1f}), chi-square {:.1f} for {} dof, "
      "p = {:.3g}",
      cage, k.consistent ? "consistent" : "inconsistent", k.coil_constant_error_ppm(0), k.coil_constant_error_ppm(1),
      k.coil_constant_error_ppm(2), k.coil_constant_sigma_ppm(0), k.coil_constant_sigma_ppm(1),
      k.coil_constant_sigma_ppm(2), k.orthogonality_error_arcsec(0), k.orthogonality_error_arcsec(1),
      k.orthogonality_error_arcsec(2), k.orthogonality_sigma_arcsec(0), k.orthogonality_sigma_arcsec(1),
      k.orthogonality_sigma_arcsec(2), k.chi2, k.dof, k.chi2_p);
  return c;
}

std::optional<ErrorStats> score_against_reference(const ModelCalibration& m, const SensorSamples& d,
                                                  const RunRecord& run) {
  if (run.reference.empty() || !m.ok) return std::nullopt;
  std::vector<double> holdout, all;
  for (const auto& [index, raws] : d.raw_by_setpoint) {
    const auto r = run.reference.find(index);
    const store::SetpointRecord* p = run.setpoint(index);
    if (r == run.reference.end() || !p || raws.empty() || p->role == store::SetpointRole::ambient) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& x : raws) mean += x / static_cast<double>(raws.size());
    const double e = (m.alignment * (m.Kc * mean + m.bc)).norm() - r->second.magnitude_uT;
    all.push_back(e);
    if (p->role == store::SetpointRole::holdout) holdout.push_back(e);
  }
  if (all.empty()) return std::nullopt;
  return error_stats(holdout.empty() ? all : holdout);
}

}  // namespace hh::analysis
