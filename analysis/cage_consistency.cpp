// SPDX-License-Identifier: MIT
#include "analysis/cage_consistency.hpp"

#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "analysis/calibrations.hpp"
#include "cage/cage_config.hpp"
#include "cage/scalar_characterization.hpp"
#include "common/errors.hpp"
#include "common/toml_config.hpp"

namespace hh::analysis {
namespace {

Eigen::Vector3d vec(const store::Vec3& v) { return {v[0], v[1], v[2]}; }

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
  return over != ctx.commanded.end() ? over->second : vec(p.commanded_uT);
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

}  // namespace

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
    o.currents_A = current != ctx.current_A.end() ? current->second : vec(p->current_A);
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
          sum += vec(p.commanded_uT) - config.coil_matrix_uT_per_A * vec(p.current_A);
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
