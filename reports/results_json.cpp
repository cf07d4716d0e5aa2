// SPDX-License-Identifier: MIT
#include "reports/results_json.hpp"

#include <cmath>
#include <string_view>

#include "calib_io/calibration_json.hpp"
#include "common/eigen_json.hpp"
#include "metrology/parameters.hpp"
#include "metrology/symmetric_gauge.hpp"
#include "reports/diagnostics_json.hpp"
#include "reports/identity_section.hpp"
#include "store/sim_truth.hpp"

namespace hh::reports {
namespace {

using namespace analysis;
namespace key = store::meta_key;
namespace ck = calib_io::calibration_key;  // the calibration JSON's keys, shared with its reader

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

template <typename T>
nlohmann::json optional_json(const std::optional<T>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

void put_stats(nlohmann::json& j, const std::string& prefix, const std::string& unit, const ErrorStats& s) {
  j[prefix + "_rms_" + unit] = s.n ? nlohmann::json(s.rms) : nlohmann::json(nullptr);
  j[prefix + "_p95_" + unit] = s.n ? nlohmann::json(s.p95) : nlohmann::json(nullptr);
  j[prefix + "_max_" + unit] = s.n ? nlohmann::json(s.max) : nlohmann::json(nullptr);
}

nlohmann::json meta_value(const RunRecord& run, std::string_view key) {
  const auto v = run.meta_value(key);
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

nlohmann::json jv(const std::vector<double>& v) { return nlohmann::json(v); }

nlohmann::json noise_json(const calib::NoiseComponents& n) {
  return {{"white_per_sample_nT", 1e3 * n.white_per_sample_uT},
          {"white_mean_nT", 1e3 * n.white_mean_uT},
          {"per_dwell_nT", 1e3 * n.per_dwell_uT},
          {"drift_nT", 1e3 * n.drift_uT},
          {"drift_correlation", n.drift_correlation},
          {"flicker_nT", 1e3 * n.flicker_uT},
          {"chi2_white_per_dof", n.chi2_white_per_dof},
          {"dominant", n.dominant()},
          {"dwells", n.dwells}};
}

// `scored`: the calibration as it is scored (R·Kc, R·bc), for the lines' σ in the symmetric gauge; null: none.
nlohmann::json budget_json(const metrology::Budget& b, const metrology::FitParams* scored) {
  nlohmann::json lines = nlohmann::json::array();
  const metrology::SourceFigures& total = b.lines.back().figures;
  auto share = [](const Eigen::Vector3d& part, const Eigen::Vector3d& whole) {
    Eigen::Vector3d s = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k)
      if (whole(k) > 0) s(k) = part(k) * part(k) / (whole(k) * whole(k));
    return s;
  };
  for (const auto& l : b.lines) {
    if (l.source != "total" && l.covariance.isZero()) continue;  // a source this run does not state
    const double a = total.angle_arcsec > 0
                         ? l.figures.angle_arcsec * l.figures.angle_arcsec / (total.angle_arcsec * total.angle_arcsec)
                         : 0.0;
    nlohmann::json line = nlohmann::json::object();
    line["source"] = l.source;
    line["offset_nT"] = json_of(l.figures.offset_nT);
    line["scale_ppm"] = json_of(l.figures.scale_ppm);
    line["angle_arcsec"] = l.figures.angle_arcsec;
    // Each line's σ of every parameter (the gauge of sigma_total_Kc): what `harness compare` needs to know which
    // part of the total two runs on the same cage share.
    line["sigma_Kc"] = json_of(metrology::sigma_Kc_of(l.covariance));
    line["sigma_bc"] = json_of(metrology::sigma_bc_of(l.covariance));
    if (scored) {
      const metrology::Matrix12d sym = metrology::symmetric_gauge_covariance(*scored, l.covariance);
      line["sigma_Kc_symmetric"] = json_of(metrology::sigma_Kc_of(sym));
      line["sigma_bc_symmetric"] = json_of(metrology::sigma_bc_of(sym));
    }
    // Each line's share of each figure's variance: what dominates (the cage, the sensor) at a glance.
    nlohmann::json s = nlohmann::json::object();
    s["offset"] = json_of(share(l.figures.offset_nT, total.offset_nT));
    s["scale"] = json_of(share(l.figures.scale_ppm, total.scale_ppm));
    s["angle"] = a;
    line["share"] = std::move(s);
    lines.push_back(std::move(line));
  }
  return lines;
}

void put_true_scores(nlohmann::json& sc, const TrueScores& t) {
  put_stats(sc, "magnitude", "uT", t.magnitude_uT);
  put_stats(sc, "vector", "uT", t.vector_uT);
  put_stats(sc, "angle", "deg", t.angle_deg);
  sc["n"] = t.readings;
  sc["within_U95"] = optional_json(t.within_U95);
}

nlohmann::json joint_terms_json(const JointSensorTerms& t) {
  nlohmann::json j;
  j["intrinsic"] = {{"scale_error_ppm", json_of(Eigen::Vector3d(t.intrinsic.head<3>()))},
                    {"scale_sigma_ppm", json_of(Eigen::Vector3d(t.intrinsic_sigma.head<3>()))},
                    {"nonorthogonality_arcsec", json_of(Eigen::Vector3d(t.intrinsic.segment<3>(3)))},
                    {"nonorthogonality_sigma_arcsec", json_of(Eigen::Vector3d(t.intrinsic_sigma.segment<3>(3)))},
                    {"offset_nT", json_of(Eigen::Vector3d(t.intrinsic.tail<3>()))},
                    {"offset_sigma_nT", json_of(Eigen::Vector3d(t.intrinsic_sigma.tail<3>()))}};
  auto term = [](bool fitted, const Eigen::Vector3d& v, const Eigen::Vector3d& s) {
    return fitted ? nlohmann::json{{"value", json_of(v)}, {"sigma", json_of(s)}} : nlohmann::json(nullptr);
  };
  j["quadratic_per_uT"] = term(t.quadratic, t.quadratic_per_uT, t.quadratic_sigma_per_uT);
  j["cubic_per_uT2"] = term(t.cubic, t.cubic_per_uT2, t.cubic_sigma_per_uT2);
  j["sensitivity_tempco_per_C"] = term(t.temperature, t.sensitivity_tempco_per_C, t.sensitivity_tempco_sigma_per_C);
  j["offset_tempco_uT_per_C"] = term(t.temperature, t.offset_tempco_uT_per_C, t.offset_tempco_sigma_uT_per_C);
  j["parameters_at_C"] = optional_json(t.parameters_at_C);
  j["rotation"] = json_of(t.rotation);
  j["rotation_sigma_deg"] = json_of(t.rotation_sigma_deg);
  nlohmann::json noise = nlohmann::json::array();
  for (const auto& n : t.noise) noise.push_back(noise_json(n));
  j["noise"] = noise;
  j["selection"] = t.selection;
  return j;
}

nlohmann::json pairs_json(const std::array<std::array<double, 2>, 3>& v) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& a : v) j.push_back({a[0], a[1]});
  return j;
}

nlohmann::json joint_cage_json(const JointCageAnalysis& j) {
  nlohmann::json o = {{"coil_constant_error_ppm", json_of(j.coil_constant_error_ppm)},
                      {"coil_constant_sigma_ppm", json_of(j.coil_constant_sigma_ppm)},
                      {"orthogonality_error_arcsec", json_of(j.orthogonality_error_arcsec)},
                      {"orthogonality_sigma_arcsec", json_of(j.orthogonality_sigma_arcsec)},
                      {"ambient_uT", json_of(j.ambient_uT)},
                      {"ambient_sigma_uT", json_of(j.ambient_sigma_uT)},
                      {"supply_offset_A", pairs_json(j.supply_offset_A)},
                      {"supply_offset_sigma_A", pairs_json(j.supply_offset_sigma_A)},
                      {"chi2_per_dof", j.chi2_per_dof},
                      {"common_drift_uT", j.common_drift_uT},
                      {"common_drift_correlation", j.common_drift_correlation},
                      {"common_per_dwell_uT", j.common_per_dwell_uT},
                      {"coil_matrix_uT_per_A", json_of(j.coil_matrix_uT_per_A)},
                      {"coil_constant_uT_per_A", json_of(j.coil_constant_uT_per_A)},
                      {"coil_constant_sigma_uT_per_A", json_of(j.coil_constant_sigma_uT_per_A)},
                      {"orthogonality_arcsec", json_of(j.orthogonality_arcsec)},
                      {"drift_degree", j.drift_degree},
                      {"orientation_sigma_arcsec", j.orientation_sigma_arcsec},
                      {"reference_noise", noise_json(j.reference_noise)},
                      {"setpoints", j.setpoints},
                      {"observations", j.observations},
                      {"parameters", j.parameters},
                      {"selection", j.selection}};
  nlohmann::json fitted = nlohmann::json::array();
  for (const auto& a : j.supply_offset_fitted) fitted.push_back({a[0], a[1]});
  o["supply_offset_fitted"] = fitted;
  return o;
}

nlohmann::json cage_json(const std::optional<ReferenceAnalysis>& reference) {
  nlohmann::json c = {{"consistency", nullptr}, {"reference", nullptr}, {"joint", nullptr}, {"sim_truth", nullptr}};
  if (!reference) return c;
  const ReferenceAnalysis& r = *reference;
  c["name"] = r.cage_name;
  c["reference"] = {{"instrument", r.instrument},
                    {"connection", r.connection},
                    {"setpoints", r.setpoints},
                    {"stated_sigma_nT", 1e3 * r.stated_sigma_uT},
                    {"scale_sigma_ppm", 1e6 * r.scale_sigma},
                    {"commanded_minus_reference_rms_nT", 1e3 * r.commanded_minus_reference_uT.rms},
                    {"commanded_minus_reference_mean_nT", 1e3 * r.commanded_minus_reference_uT.mean},
                    {"commanded_minus_reference_max_nT", 1e3 * r.commanded_minus_reference_uT.max}};
  if (const auto& k = r.consistency)
    c["consistency"] = {{"coil_constant_error_ppm", json_of(k->coil_constant_error_ppm)},
                        {"coil_constant_sigma_ppm", json_of(k->coil_constant_sigma_ppm)},
                        {"orthogonality_error_arcsec", json_of(k->orthogonality_error_arcsec)},
                        {"orthogonality_sigma_arcsec", json_of(k->orthogonality_sigma_arcsec)},
                        {"chi2", k->chi2},
                        {"dof", k->dof},
                        {"chi2_p", k->chi2_p},
                        {"alpha", k->alpha},
                        {"consistent", k->consistent},
                        {"uncertainty_stated", k->uncertainty_stated},
                        {"setpoints", k->setpoints},
                        {"fit_residual_rms_nT", k->fit_residual_rms_nT},
                        {"fit_chi2_per_dof", k->fit_chi2_per_dof},
                        {"basis", k->basis},
                        {"method", k->method == analysis::CageConsistencyResult::Method::joint ? "joint" : "scalar"},
                        {"measured_coil_constant_uT_per_A", json_of(k->measured_coil_constant_uT_per_A)},
                        {"measured_coil_constant_sigma_uT_per_A", json_of(k->measured_coil_constant_sigma_uT_per_A)},
                        {"measured_orthogonality_arcsec", json_of(k->measured_orthogonality_arcsec)},
                        {"measured_orthogonality_sigma_arcsec", json_of(k->measured_orthogonality_sigma_arcsec)},
                        {"findings", k->findings}};
  else
    c["consistency_refused"] = r.consistency_refusal;
  if (r.joint) {
    c["joint"] = joint_cage_json(*r.joint);
    if (const auto& t = r.joint->truth)
      c["sim_truth"] = {{"coil_constant_uT_per_A", json_of(t->coil_constant_uT_per_A)},
                        {"coil_constant_error_ppm", json_of(t->coil_constant_error_ppm)},
                        {"orthogonality_arcsec", json_of(t->orthogonality_arcsec)},
                        {"orthogonality_error_arcsec", json_of(t->orthogonality_error_arcsec)},
                        {"supply_offset_A", pairs_json(t->supply_offset_A)}};
    else
      c["sim_truth"] = nullptr;
  } else {
    c["joint"] = nullptr;
    c["joint_refused"] = r.joint_refusal;
    c["sim_truth"] = nullptr;
  }
  return c;
}

nlohmann::json step_scores_json(const SensorAnalysis& s) {
  nlohmann::json o;
  o["steps_model"] = to_string(s.scores_model);
  if (const auto& r = s.reference_magnitude_uT)
    o["reference"] = {{"setpoints", r->n},
                      {"magnitude_rms_nT", 1e3 * r->rms},
                      {"magnitude_mean_nT", 1e3 * r->mean},
                      {"magnitude_max_nT", 1e3 * r->max}};
  else
    o["reference"] = nullptr;
  if (const auto& l = s.linearity)
    o["linearity"] = {{"magnitudes_uT", jv(l->magnitudes_uT)},
                      {"scale_error_ppm", jv(l->scale_error_ppm)},
                      {"scale_error_sigma_ppm", jv(l->scale_error_sigma_ppm)},
                      {"slope_ppm_per_10uT", l->slope_ppm_per_10uT},
                      {"slope_sigma_ppm_per_10uT", l->slope_sigma_ppm_per_10uT},
                      {"max_deviation_nT", l->max_deviation_nT}};
  else
    o["linearity"] = nullptr;
  if (const auto& z = s.zero_field)
    o["zero_field"] = {{"offset_nT", json_of(z->offset_nT)}, {"sigma_nT", json_of(z->sigma_nT)}, {"steps", z->steps}};
  else
    o["zero_field"] = nullptr;
  if (const auto& a = s.axis_sweeps)
    o["axis_sweeps"] = {{"scale_error_ppm", json_of(a->scale_error_ppm)},
                        {"orthogonality_arcsec", json_of(a->orthogonality_arcsec)}};
  else
    o["axis_sweeps"] = nullptr;
  return o;
}

// The run's identity and progress: its metadata, set points and supplies.
nlohmann::json run_json(const analysis::RunAnalysis& run) {
  nlohmann::json r;
  const RunRecord& record = run.record;
  for (const std::string_view k :
       {key::status, key::scenario_name, key::scenario_path, key::scenario_sha256, key::cage_path, key::cage_sha256,
        key::software_version, key::git_revision, key::magnetic_model, key::magnetic_model_epoch, key::started_utc,
        key::ended_utc, key::mode, key::seed, key::sim_config_sha256, key::sim_profile, key::sim_profile_sha256})
    r[std::string(k)] = meta_value(record, k);
  r["scenario"] = meta_value(record, key::scenario_name);
  r["setpoints_committed"] = record.setpoints.size();
  const auto planned = record.meta_value(key::setpoints_planned);
  r["setpoints_planned"] = planned ? nlohmann::json(std::stoi(*planned)) : nlohmann::json(nullptr);
  r["verdict"] = to_string(run.verdict);
  r["supplies"] = supplies_json(record);
  return r;
}

void put_symmetric(nlohmann::json& c, const ModelCalibration& m) {
  if (!m.symmetric) return;
  c["symmetric_Kc"] = json_of(m.symmetric->Kc);
  c["symmetric_bc"] = json_of(m.symmetric->bc);
  c["sigma_total_Kc_symmetric"] = json_of(m.sigma_total_Kc_symmetric);
  c["sigma_total_bc_symmetric"] = json_of(m.sigma_total_bc_symmetric);
}

// The joint model's simulated truth: its intrinsic parameters and temperature coefficients.
nlohmann::json joint_truth_json(const JointSensorTerms& t) {
  const Eigen::Matrix<double, 9, 1>& ti = *t.truth_intrinsic;
  nlohmann::json st;
  st["intrinsic"] = {{"scale_error_ppm", json_of(Eigen::Vector3d(ti.head<3>()))},
                     {"nonorthogonality_arcsec", json_of(Eigen::Vector3d(ti.segment<3>(3)))},
                     {"offset_nT", json_of(Eigen::Vector3d(ti.tail<3>()))}};
  const auto& a = t.truth_sensitivity_tempco_per_C;
  const auto& b = t.truth_offset_tempco_uT_per_C;
  st["sensitivity_tempco_per_C"] = a ? json_of(*a) : nlohmann::json(nullptr);
  st["offset_tempco_uT_per_C"] = b ? json_of(*b) : nlohmann::json(nullptr);
  return st;
}

nlohmann::json truth_errors_json(const TruthErrors& e) {
  return {{"scale_error_ppm", e.scale_error_ppm},
          {"offset_error_nT", e.offset_error_nT},
          {"rotation_error_deg", optional_json(e.rotation_error_deg)},
          {"chip_scale_error_ppm", e.chip_scale_error_ppm},
          {"chip_offset_error_nT", e.chip_offset_error_nT},
          {"Kc_error", json_of(e.Kc_error)},
          {"bc_error_uT", json_of(e.bc_error_uT)}};
}

// One model of one sensor: its calibration block, and its lines in the sensor's budget, accuracy, scores and
// truth blocks (`o` is the sensor's object).
void put_model(nlohmann::json& o, const ModelCalibration& m) {
  const std::string name = to_string(m.kind);
  nlohmann::json& c = o[ck::results_calibration][name];
  if (!m.ok) {
    c[ck::refused] = m.refusal;
    return;
  }
  c[ck::Kc] = json_of(m.Kc);
  c[ck::bc] = json_of(m.bc);
  c["H0"] = m.H0;
  c["coverage"] = m.coverage;
  c[ck::sigma_Kc] = json_of(m.sigma_Kc);
  c[ck::sigma_bc] = json_of(m.sigma_bc);
  c["residual_rms_uT"] = m.residual_rms_uT;
  if (m.budget) {
    c["sigma_total_Kc"] = json_of(m.budget->sigma_total_Kc);
    c["sigma_total_bc"] = json_of(m.budget->sigma_total_bc);
    const metrology::FitParams scored{m.alignment * m.Kc, m.alignment * m.bc};
    const bool symmetric = m.symmetric && m.kind != Model::vector && !m.joint;
    o["budget"][name] = budget_json(*m.budget, symmetric ? &scored : nullptr);
  } else {
    c["sigma_total_Kc"] = nullptr;
    c["sigma_total_bc"] = nullptr;
    o["budget"][name] = nullptr;
  }
  if (m.accuracy)
    o["accuracy"][name] = {{"vector_U95_uT", m.accuracy->vector_U95_uT},
                           {"magnitude_U95_uT", m.accuracy->magnitude_U95_uT},
                           {"angle_U95_deg", m.accuracy->angle_U95_deg},
                           {"basis", m.accuracy->basis}};
  else
    o["accuracy"][name] = nullptr;
  if (m.joint) {
    const nlohmann::json terms = joint_terms_json(*m.joint);
    for (const auto& [k, v] : terms.items()) c[k] = v;
    put_symmetric(c, m);
    if (m.joint->truth_intrinsic) c["sim_truth"] = joint_truth_json(*m.joint);
  } else if (m.kind != Model::vector) {
    c["predicted_sigma_offset_nT"] = json_of(m.predicted_sigma_offset_nT);
    c["predicted_sigma_scale_ppm"] = json_of(m.predicted_sigma_scale_ppm);
    c["alignment_rotation"] = json_of(m.alignment);
    put_symmetric(c, m);
  }
  if (m.vector) {
    c["K"] = json_of(m.vector->K);
    c["b_uT"] = json_of(m.vector->b);
    c["mounting_rotation"] = json_of(m.vector->rotation);
    c["mounting_rotation_angle_deg"] = m.vector->rotation_angle_deg;
    c["sigma_rotation_vector_deg"] = json_of(m.vector->sigma_rotation_vector_deg);
  }
  nlohmann::json& sc = o["scores"][name];
  put_stats(sc, "magnitude", "uT", m.scores.magnitude_uT);
  put_stats(sc, "vector", "uT", m.scores.vector_uT);
  put_stats(sc, "angle", "deg", m.scores.angle_deg);
  sc["n"] = m.scores.magnitude_uT.n;
  if (m.scores_true) put_true_scores(o["scores_true"][name], *m.scores_true);
  if (m.truth) o["truth_errors"][name] = truth_errors_json(*m.truth);
}

// A simulated sensor's truth: through the cage, and the chip alone (null keys for a real run).
void put_sensor_truth(nlohmann::json& o, const std::optional<SensorTruthView>& truth) {
  if (!truth) {
    o["sim_noise_uT"] = nullptr;
    o["sim_truth"] = nullptr;
    o["sim_cage_scale_error_ppm"] = nullptr;
    o["sim_cage_offset_error_nT"] = nullptr;
    return;
  }
  o["sim_noise_uT"] = optional_json(truth->noise_uT);
  // The ideal calibration of this run: Kc = K⁻¹, bc = −K⁻¹·b of the sensor seen through the cage.
  const store::IdealCalibration ideal = store::ideal_calibration(truth->K, truth->b_uT);
  o["sim_truth"] = {
      {"K", json_of(truth->K)}, {"b_uT", json_of(truth->b_uT)}, {"Kc", json_of(ideal.Kc)}, {"bc", json_of(ideal.bc)}};
  // The chip itself against the true field: what a perfect cage would give.
  const store::IdealCalibration chip = store::ideal_calibration(truth->chip_K, truth->chip_b_uT);
  o["sim_truth"]["chip"] = {{"K", json_of(truth->chip_K)},
                            {"b_uT", json_of(truth->chip_b_uT)},
                            {"Kc", json_of(chip.Kc)},
                            {"bc", json_of(chip.bc)}};
  o["sim_cage_scale_error_ppm"] = optional_json(truth->cage_scale_error_ppm);
  o["sim_cage_offset_error_nT"] = optional_json(truth->cage_offset_error_nT);
}

nlohmann::json checks_json(const std::vector<Check>& checks) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& c : checks) {
    nlohmann::json check = {{"name", to_string(c.name)},
                            {"model", to_string(c.model)},
                            {"value", number_or_null(c.value)},
                            {"threshold", c.threshold},
                            {"pass", c.pass}};
    if (!c.detail.empty()) check["detail"] = c.detail;
    a.push_back(std::move(check));
  }
  return a;
}

nlohmann::json sensor_json(const SensorAnalysis& s, const RunRecord& record) {
  nlohmann::json o;
  o["identity"] = sensor_identity_json(record, s.name);
  o["n_samples"] = s.n_samples;
  o["n_flagged"] = s.flagged.total;
  o["n_fit"] = s.n_fit;
  o["n_holdout"] = s.n_holdout;
  o[ck::results_calibration] = nlohmann::json::object();
  o["budget"] = nlohmann::json::object();
  o["accuracy"] = nlohmann::json::object();
  o["scores"] = step_scores_json(s);
  o["scores_true"] = record.truth.empty() ? nlohmann::json(nullptr) : nlohmann::json::object();
  for (const auto& m : s.models) put_model(o, m);
  put_sensor_truth(o, s.truth);
  const DriftAnalysis& d = s.drift;
  o["drift"] = {{"max_uT", optional_json(d.max_uT)},
                {"rate_uT_per_h", d.rate_uT_per_h ? json_of(*d.rate_uT_per_h) : nlohmann::json(nullptr)},
                {"ambient_checks", d.ambient_track.size()},
                {"checks_agree_p", optional_json(d.checks_agree_p)},
                {"correction_degree", d.correction_degree},
                {"correction_max_uT", d.correction_max_uT}};
  if (s.orbit_error_uT) {
    o["orbit"] = nlohmann::json::object();
    put_stats(o["orbit"], "vector", "uT", *s.orbit_error_uT);
    o["orbit"]["setpoints"] = s.orbit.size();
  } else {
    o["orbit"] = nullptr;
  }
  o["checks"] = checks_json(s.checks);
  o["verdict"] = to_string(s.verdict);
  o["verdict_basis"] = s.verdict_basis;
  o["accuracy_claim_model"] = to_string(s.claim_model);
  o["diagnostics"] = diagnostics_json(s);
  return o;
}

}  // namespace

nlohmann::json results_json(const analysis::RunAnalysis& run) {
  nlohmann::json j;
  j["schema"] = kResultsSchema;
  j["run"] = run_json(run);
  nlohmann::json& sensors = j[ck::results_sensors];
  sensors = nlohmann::json::object();
  for (const auto& s : run.sensors) sensors[s.name] = sensor_json(s, run.record);
  if (run.sensors_compared_uT) {
    j["sensors_compared"] = nlohmann::json::object();
    put_stats(j["sensors_compared"], "vector", "uT", *run.sensors_compared_uT);
    j["sensors_compared"]["setpoints"] = run.sensors_compared_uT->n;
  } else {
    j["sensors_compared"] = nullptr;
  }
  j["cage"] = cage_json(run.reference);
  j["uncertainty"] = {{"propagation", run.propagation},
                      {"current_choice", run.current_choice},
                      {"cage_uncertainty_source", optional_json(run.cage_uncertainty_source)}};
  j["warnings"] = run.warnings;
  j["diagnostics"] = run_diagnostics_json(run.diagnostics);
  return j;
}

}  // namespace hh::reports
