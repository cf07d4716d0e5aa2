// SPDX-License-Identifier: MIT
#include "analysis/joint_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include <Eigen/LU>
#include <fmt/format.h>

#include "analysis/truth_comparison.hpp"
#include "calib/coverage.hpp"
#include "calib/errors.hpp"
#include "calib/noise_model.hpp"
#include "common/eigen_json.hpp"
#include "metrology/accuracy.hpp"
#include "metrology/budget.hpp"
#include "metrology/symmetric_gauge.hpp"

namespace hh::analysis {
namespace {

using store::SetpointRole;

double mid(const store::SetpointRecord& p) { return 0.5 * (p.t_start_s + p.t_end_s); }

Eigen::Vector3d currents_of(const store::SetpointRecord& p, const CageContext& ctx) {
  if (p.coils_off) return Eigen::Vector3d::Zero();
  const auto it = ctx.current_A.find(p.index);
  return it != ctx.current_A.end() ? it->second : p.current_A;
}

Eigen::Vector3d commanded_of(const store::SetpointRecord& p, const CageContext& ctx) {
  const auto over = ctx.commanded.find(p.index);
  return over != ctx.commanded.end() ? over->second : p.commanded_uT;
}

// The simulated board's temperature (docs/simulation.md, "Chips"): start + warm-up·(1 − e^(−t/τ)) + drift·t +
// swing·sin(2πt/period), from the truth's temperature_profile.
std::optional<double> true_temperature_C(const nlohmann::json& details, double t_s) {
  if (!details.contains("temperature_profile")) return std::nullopt;
  const auto& p = details.at("temperature_profile");
  double T = p.value("start_C", 25.0) + p.value("drift_C_per_h", 0.0) * t_s / 3600;
  const double warm = p.value("warmup_C", 0.0), tau = p.value("warmup_tau_s", 900.0);
  if (warm != 0) T += warm * (1 - std::exp(-std::max(0.0, t_s) / tau));
  const double swing = p.value("swing_C", 0.0), period = p.value("swing_period_s", 3600.0);
  if (swing != 0) T += swing * std::sin(2 * std::numbers::pi * t_s / period);
  return T;
}

// x from u = x + k2·x² + k3·x³ (Newton from x = u; the terms are small).
double inverse_nonlinearity(double u, double k2, double k3) {
  double x = u;
  for (int i = 0; i < 6; ++i) {
    const double f = x + k2 * x * x + k3 * x * x * x - u, d = 1 + 2 * k2 * x + 3 * k3 * x * x;
    x -= f / d;
  }
  return x;
}

const calib::JointSensorResult* sensor_of(const calib::JointResult& fit, const std::string& name) {
  for (const auto& s : fit.sensors)
    if (s.name == name) return &s;
  return nullptr;
}

}  // namespace

std::optional<std::string> noise_warning(const std::string& channel, std::span<const calib::NoiseComponents> axes,
                                         double mains_hz) {
  const char* const names[] = {"x", "y", "z"};
  using calib::NoiseComponent;
  std::map<NoiseComponent, std::vector<std::size_t>> by_component;  // the axes each component dominates
  for (std::size_t a = 0; a < axes.size(); ++a) by_component[axes[a].dominant_component()].push_back(a);
  if (by_component.size() == 1 && by_component.begin()->first == NoiseComponent::white) return std::nullopt;
  const auto list = [&](const std::vector<std::size_t>& which, auto value) {
    std::string s;
    for (const std::size_t a : which) s += fmt::format("{}{:.3g}", s.empty() ? "" : ", ", value(axes[a]));
    return s;
  };
  const auto axis_names = [&](const std::vector<std::size_t>& which) {
    if (axes.size() == 1) return std::string("|B|");
    std::string s;
    for (const std::size_t a : which) s += fmt::format("{}{}", s.empty() ? "" : ", ", names[a]);
    return s;
  };
  std::string parts;
  for (const NoiseComponent component : {NoiseComponent::per_dwell, NoiseComponent::drift}) {
    const auto it = by_component.find(component);
    if (it == by_component.end()) continue;
    const std::vector<std::size_t>& w = it->second;
    const bool per_dwell = component == NoiseComponent::per_dwell;
    parts += fmt::format(
        "{}{} on {}: {} nT per dwell mean against the white noise's {} nT ({} nT per sample; per dwell {} nT, "
        "drift {} nT with correlation {} from one set point to the next)",
        parts.empty() ? "" : "; ",
        per_dwell ? "a constant per dwell (component per_dwell)"
                  : "a slow drift from set point to set point "
                    "(component drift)",
        axis_names(w),
        list(w, [&](const calib::NoiseComponents& n) { return 1e3 * (per_dwell ? n.per_dwell_uT : n.drift_uT); }),
        list(w, [](const calib::NoiseComponents& n) { return 1e3 * n.white_mean_uT; }),
        list(w, [](const calib::NoiseComponents& n) { return 1e3 * n.white_per_sample_uT; }),
        list(w, [](const calib::NoiseComponents& n) { return 1e3 * n.per_dwell_uT; }),
        list(w, [](const calib::NoiseComponents& n) { return 1e3 * n.drift_uT; }),
        list(w, [](const calib::NoiseComponents& n) { return n.drift_correlation; }));
  }
  const bool drift = by_component.contains(NoiseComponent::drift);
  std::string cause =
      mains_hz > 0
          ? fmt::format(
                "its samples were spread over whole {:g} Hz periods, so look for pickup or ripple at another "
                "frequency, settling (settle_s){}",
                mains_hz, drift ? ", or a slow change of the ambient or the board temperature" : "")
          : std::string(
                "its samples were evenly spaced (mains_Hz = 0), so mains pickup and supply ripple alias into "
                "the dwell means: set mains_Hz to the lab's mains");
  return fmt::format(
      "{}: noise: the largest component of its dwell means' noise is {}. The joint fit weights with it and carries "
      "it in the budget lines per_dwell and drift; {}",
      channel, parts, cause);
}

Eigen::Vector3d joint_field_uT(const calib::JointCageResult& cage, const store::SetpointRecord& p,
                               const Eigen::Vector3d& currents_A) {
  Eigen::Vector3d I = currents_A;
  if (p.coils_off) I.setZero();
  for (std::size_t k = 0; k < 3; ++k) {
    const double i = I(static_cast<Eigen::Index>(k));
    if (i != 0) I(static_cast<Eigen::Index>(k)) += cage.offset_A[k][i > 0 ? 0 : 1];
  }
  return cage.coil_matrix_uT_per_A * I + cage.ambient_at(mid(p));
}

std::optional<JointRun> fit_joint_run(const RunRecord& run, const CageContext& ctx,
                                      std::vector<std::string>& warnings, std::string& refusal) {
  if (run.reference.empty()) return std::nullopt;
  if (!ctx.cage) {
    refusal = "the run recorded no cage configuration (the joint fit starts from it and reports in its orientation)";
    warnings.push_back("no joint calibration: " + refusal);
    return std::nullopt;
  }
  JointRun j;
  j.mains_hz = run.mains_hz();
  std::vector<calib::JointSetpoint> setpoints;
  std::map<int, std::size_t> position;
  Eigen::Vector3d ambient_sum = Eigen::Vector3d::Zero();
  int ambient_n = 0;
  for (const auto& p : run.setpoints) {
    calib::JointSetpoint s;
    s.t_s = mid(p);
    s.currents_A = currents_of(p, ctx);
    if (const auto r = run.reference.find(p.index); r != run.reference.end()) {
      s.reference_uT = r->second.magnitude_uT;
      s.reference_sigma_uT = r->second.sigma_uT;
    }
    position[p.index] = setpoints.size();
    setpoints.push_back(s);
    ambient_sum += commanded_of(p, ctx) - ctx.cage->coil_uT_per_A * s.currents_A;
    ++ambient_n;
  }
  std::vector<calib::JointSensor> sensors;
  for (const auto& [name, samples] : run.samples) {
    calib::JointSensor js;
    js.name = name;
    js.dwells.resize(setpoints.size());
    const std::optional<BoardTemperature> temperature = board_temperature(samples, run);
    j.temperature[name] = temperature;
    std::map<int, std::pair<std::vector<double>, std::vector<Eigen::Vector3d>>> by_setpoint;
    for (const auto& s : samples) {
      const auto* p = run.setpoint(s.setpoint);
      if (s.flags != 0 || !p || p->role == SetpointRole::holdout) continue;
      auto& [t, v] = by_setpoint[s.setpoint];
      t.push_back(s.t_s);
      v.push_back(s.field_uT);
    }
    for (const auto& [index, tv] : by_setpoint) {
      const auto& [t, v] = tv;
      const auto n = static_cast<Eigen::Index>(t.size());
      Eigen::VectorXd times(n);
      Eigen::Matrix3Xd values(3, n);
      for (Eigen::Index k = 0; k < n; ++k) {
        times(k) = t[std::size_t(k)];
        values.col(k) = v[std::size_t(k)];
      }
      calib::SensorDwell d;
      d.mean_uT = values.rowwise().mean();
      d.samples = static_cast<int>(n);
      const calib::DwellScatter sc = calib::dwell_scatter(times, values, j.mains_hz);
      d.scatter_ss_uT2 = sc.ss_uT2;
      d.scatter_dof = sc.dof;
      if (temperature) d.temperature_C = temperature->smoothed(mid(*run.setpoint(index)));
      js.dwells[position.at(index)] = d;
    }
    sensors.push_back(std::move(js));
  }
  calib::JointOptions o;
  o.configured_coil_matrix_uT_per_A = ctx.cage->coil_uT_per_A;
  o.configured_ambient_uT = ambient_n ? Eigen::Vector3d(ambient_sum / ambient_n) : Eigen::Vector3d::Zero();
  if (ctx.cage->uncertainty)
    o.coil_matrix_covariance = metrology::coil_covariance_per_element(ctx.cage->uncertainty->matrix_sigma_uT_per_A);
  o.reference_scale_sigma = ctx.reference_scale_sigma;
  o.mains_hz = j.mains_hz;
  try {
    j.fit = calib::fit_joint(setpoints, sensors, o);
  } catch (const calib::CalibrationRefused& e) {
    refusal = e.what();
    warnings.push_back("no joint calibration: " + refusal);
    return std::nullopt;
  }
  return j;
}

JointCageAnalysis joint_cage_analysis(const JointRun& joint, const CageContext& ctx, const RunRecord& run) {
  const calib::JointCageResult& c = joint.fit.cage;
  JointCageAnalysis a;
  a.coil_matrix_uT_per_A = c.coil_matrix_uT_per_A;
  a.coil_constant_uT_per_A = c.shape.coil_constant_uT_per_A;
  a.orthogonality_arcsec = c.shape.orthogonality_arcsec;
  const Eigen::Matrix<double, 6, 1> sd = c.shape_covariance.total.diagonal().cwiseMax(0.0).cwiseSqrt();
  a.coil_constant_sigma_uT_per_A = sd.head<3>();
  a.orthogonality_sigma_arcsec = sd.tail<3>();
  const calib::CoilShape configured = calib::coil_shape(ctx.cage->coil_uT_per_A);
  a.coil_constant_error_ppm =
      1e6 *
      (a.coil_constant_uT_per_A - configured.coil_constant_uT_per_A).cwiseQuotient(configured.coil_constant_uT_per_A);
  a.coil_constant_sigma_ppm = 1e6 * a.coil_constant_sigma_uT_per_A.cwiseQuotient(configured.coil_constant_uT_per_A);
  a.orthogonality_error_arcsec = a.orthogonality_arcsec - configured.orthogonality_arcsec;
  Eigen::Matrix<double, 6, 6> to_units = Eigen::Matrix<double, 6, 6>::Identity();
  for (int k = 0; k < 3; ++k) to_units(k, k) = 1e6 / configured.coil_constant_uT_per_A(k);
  a.shape_covariance = to_units * c.shape_covariance.total * to_units;
  a.ambient_uT = c.ambient_uT;
  a.ambient_sigma_uT = c.ambient_sigma_uT;
  a.supply_offset_A = c.offset_A;
  a.supply_offset_sigma_A = c.offset_sigma_A;
  a.supply_offset_fitted = c.offset_fitted;
  a.chi2_per_dof = c.reference_chi2_per_dof;
  a.common_drift_uT = c.common_drift_uT;
  a.common_drift_correlation = c.common_drift_correlation;
  a.common_per_dwell_uT = c.common_per_dwell_uT;
  a.drift_degree = c.drift_degree;
  a.orientation_sigma_arcsec = c.orientation_sigma_arcsec;
  a.reference_noise = c.reference_noise;
  a.selection = joint.fit.selection;
  a.setpoints = joint.fit.setpoints;
  a.observations = joint.fit.observations;
  a.parameters = joint.fit.parameters;
  if (const auto& t = run.truth.cage) {
    // The field per set-point ampere: the true matrix with the supplies' gains; offsets per polarity as the
    // model has them (negative: −(offset + the negative polarity's own)).
    JointCageTruth tr;
    const calib::CoilShape s = calib::coil_shape(t->coil_matrix_uT_per_A * t->supply_gain.asDiagonal());
    tr.coil_constant_uT_per_A = s.coil_constant_uT_per_A;
    tr.orthogonality_arcsec = s.orthogonality_arcsec;
    tr.coil_constant_error_ppm = 1e6 * (s.coil_constant_uT_per_A - configured.coil_constant_uT_per_A)
                                           .cwiseQuotient(configured.coil_constant_uT_per_A);
    tr.orthogonality_error_arcsec = s.orthogonality_arcsec - configured.orthogonality_arcsec;
    if (t->details.contains("supplies") && t->details.at("supplies").is_array())
      for (std::size_t k = 0; k < 3 && k < t->details.at("supplies").size(); ++k) {
        const auto& sj = t->details.at("supplies")[k];
        const double o = sj.value("offset_A", 0.0), p = sj.value("negative_polarity_extra_offset_A", 0.0);
        tr.supply_offset_A[k] = {o, -(o + p)};
      }
    a.truth = tr;
  }
  return a;
}

JointView joint_view(const JointRun& joint, const calib::JointSensorResult& r, const RunRecord& run,
                     const CageContext& ctx) {
  JointView v;
  v.context = ctx;
  for (const auto& p : run.setpoints)
    v.context.commanded[p.index] = joint_field_uT(joint.fit.cage, p, currents_of(p, ctx));
  std::vector<store::SampleRecord> samples = run.samples.at(r.name);
  const auto t = joint.temperature.find(r.name);
  const BoardTemperature* board = t != joint.temperature.end() && t->second ? &*t->second : nullptr;
  for (auto& s : samples) {
    if (s.flags != 0) continue;
    for (int a = 0; a < 3; ++a) {
      double u = s.field_uT[a];
      if (r.temperature_fitted && board) {
        const double dT = board->smoothed(s.t_s) - *r.parameters_at_C;
        u = (u - r.offset_tempco_uT_per_C(a) * dT) / (1 + r.sensitivity_tempco_per_C(a) * dT);
      }
      s.field_uT[a] = inverse_nonlinearity(u, r.quadratic_per_uT(a), r.cubic_per_uT2(a));
    }
  }
  v.samples = sort_samples(samples, run, v.context.commanded, false);
  v.records = std::move(samples);
  return v;
}

std::optional<ModelCalibration> joint_calibration(const JointRun& joint, const std::string& name,
                                                  const JointView& view, const RunRecord& run,
                                                  const CageContext& ctx) {
  const calib::JointSensorResult* r = sensor_of(joint.fit, name);
  if (!r) return std::nullopt;
  ModelCalibration m;
  m.kind = Model::joint;
  m.ok = true;
  m.Kc = r->Kc;
  m.bc = r->bc_uT;
  const auto orientation = static_cast<std::size_t>(calib::kJointLineCount - 1);
  const Eigen::Matrix<double, 12, 12> statistical = r->calibration.total - r->calibration.lines[orientation];
  m.sigma_Kc = metrology::sigma_Kc_of(statistical);
  m.sigma_bc = metrology::sigma_bc_of(statistical);
  const calib::Samples& fit_raw = view.samples.fit_raw;
  if (fit_raw.cols() > 0) {
    const calib::Samples h = (m.Kc * fit_raw).colwise() + m.bc;
    m.residual_rms_uT = std::sqrt((h - view.samples.fit_cmd).colwise().squaredNorm().mean());
    m.H0 = view.samples.fit_cmd.colwise().norm().mean();
    // The coverage factor of its fit samples, as for the other models (calibrations.cpp).
    try {
      m.coverage = calib::coverage_factor(calib::hull_volume(fit_raw), m.Kc, m.H0);
    } catch (const calib::CalibrationRefused&) {
      m.coverage = 0;  // a flat set of fit samples: the other models' warning says so
    }
  }
  const metrology::FitParams at{m.Kc, m.bc};
  std::vector<std::pair<std::string, metrology::Matrix12d>> lines;
  for (std::size_t k = 0; k < calib::kJointLines.size(); ++k)
    lines.emplace_back(calib::kJointLines[k], r->calibration.lines[k]);
  m.budget = metrology::budget_of_lines(at, metrology::Propagation::linearised, lines);
  m.symmetric = metrology::symmetric_gauge(at);
  const metrology::Matrix12d sym = metrology::symmetric_gauge_covariance(at, m.budget->total_covariance);
  m.sigma_total_Kc_symmetric = metrology::sigma_Kc_of(sym);
  m.sigma_total_bc_symmetric = metrology::sigma_bc_of(sym);

  // A single reading's noise: white, and the constant per dwell and drift it carries too.
  Eigen::Vector3d raw_sigma;
  for (int a = 0; a < 3; ++a) {
    const auto& n = r->noise[std::size_t(a)];
    raw_sigma(a) = std::sqrt(n.white_per_sample_uT * n.white_per_sample_uT + n.excess_variance_uT2());
  }
  metrology::AccuracyBasis basis = accuracy_basis(ctx, true);
  basis.joint = true;
  const std::set<int> hold(view.samples.hold_setpoint.begin(), view.samples.hold_setpoint.end());
  metrology::Samples fields(3, static_cast<Eigen::Index>(hold.size()));
  Eigen::Index k = 0;
  for (const int index : hold) fields.col(k++) = view.context.commanded.at(index);
  m.accuracy = hold.empty() ? metrology::reading_accuracy_at_magnitude(at, m.budget->total_covariance, raw_sigma,
                                                                       m.H0 > 0 ? m.H0 : 50.0, basis)
                            : metrology::reading_accuracy(at, m.budget->total_covariance, raw_sigma, fields, basis,
                                                          "hold-out set points");

  JointSensorTerms t;
  t.intrinsic = calib::intrinsic_vector(r->intrinsics);
  t.intrinsic_sigma = r->intrinsic.total.diagonal().cwiseMax(0.0).cwiseSqrt();
  t.quadratic = r->quadratic_fitted;
  t.cubic = r->cubic_fitted;
  t.temperature = r->temperature_fitted;
  t.quadratic_per_uT = r->quadratic_per_uT;
  t.quadratic_sigma_per_uT = r->quadratic_sigma_per_uT;
  t.cubic_per_uT2 = r->cubic_per_uT2;
  t.cubic_sigma_per_uT2 = r->cubic_sigma_per_uT2;
  t.sensitivity_tempco_per_C = r->sensitivity_tempco_per_C;
  t.sensitivity_tempco_sigma_per_C = r->sensitivity_tempco_sigma_per_C;
  t.offset_tempco_uT_per_C = r->offset_tempco_uT_per_C;
  t.offset_tempco_sigma_uT_per_C = r->offset_tempco_sigma_uT_per_C;
  t.parameters_at_C = r->parameters_at_C;
  t.rotation = r->rotation;
  t.rotation_sigma_deg = r->rotation_sigma_deg;
  t.noise = r->noise;
  for (const auto& s : joint.fit.selection)
    if (s.rfind(name + ":", 0) == 0) t.selection.push_back(s);

  // Simulation: the chip against the field it saw (the coil matrix at its position: the fit, with one matrix for
  // the cage, finds K·M with M = C_at_sensor·C_centre⁻¹), at the temperature the estimate holds at.
  if (const store::SensorTruth* s = run.truth.sensor(name); s && run.truth.cage) {
    Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
    if (s->details.contains("coil_matrix_at_sensor_uT_per_A"))
      M = matrix3_of(s->details.at("coil_matrix_at_sensor_uT_per_A"), "coil_matrix_at_sensor_uT_per_A") *
          run.truth.cage->coil_matrix_uT_per_A.inverse();
    Eigen::Vector3d alpha = Eigen::Vector3d::Zero(), beta = Eigen::Vector3d::Zero();
    if (s->details.contains("sensitivity_tempco_per_C"))
      alpha = vector3_of(s->details.at("sensitivity_tempco_per_C"), "sensitivity_tempco_per_C");
    if (s->details.contains("board_offset_tempco_uT_per_C"))
      beta = vector3_of(s->details.at("board_offset_tempco_uT_per_C"), "board_offset_tempco_uT_per_C");
    t.truth_sensitivity_tempco_per_C = alpha;
    t.truth_offset_tempco_uT_per_C = beta;
    // Fitted coefficients: the parameters are at the reference temperature (by the channel). Otherwise at the
    // campaign's own board temperature, the truth's mean over the dwells the fit used (a channel's reading of it,
    // 0.78 °C steps, is only its label).
    double dT = 0;
    if (r->temperature_fitted) {
      dT = *r->parameters_at_C - 25.0;
    } else {
      double sum = 0;
      int n = 0;
      for (const auto& p : run.setpoints)
        if (p.role != SetpointRole::holdout)
          if (const auto T = true_temperature_C(s->details, mid(p))) {
            sum += *T - 25.0;
            ++n;
          }
      if (n) dT = sum / n;
    }
    const Eigen::Vector3d f = Eigen::Vector3d::Ones() + dT * alpha;
    const Eigen::Matrix3d K = f.asDiagonal() * s->K * M;
    const Eigen::Vector3d b = f.cwiseProduct(s->b_uT) + dT * beta;
    t.truth_intrinsic = calib::intrinsic_vector(calib::sensor_intrinsics(K, b));
    SensorTruthView tv;
    tv.noise_uT = s->noise_uT;
    tv.K = tv.chip_K = K;
    tv.b_uT = tv.chip_b_uT = b;
    compare_with_truth(m, tv);
  }
  m.joint = std::move(t);
  return m;
}

}  // namespace hh::analysis
