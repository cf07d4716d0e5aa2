#include "reports/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <nlohmann/json.hpp>

#include "calib/calibrate.hpp"
#include "calib/chi_square.hpp"
#include "calib/coverage.hpp"
#include "calib/errors.hpp"

namespace hh::reports {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

Eigen::Vector3d vec(const store::Vec3& v) { return {v[0], v[1], v[2]}; }

Eigen::Matrix3d matrix_from_json(const nlohmann::json& j) {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      m(r, c) = j.at(static_cast<std::size_t>(r)).at(static_cast<std::size_t>(c)).get<double>();
  return m;
}

Eigen::Vector3d vector_from_json(const nlohmann::json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}

// The samples of one sensor split by the role of their set point.
struct SensorData {
  calib::Samples fit_raw, fit_cmd, hold_raw, hold_cmd;
  std::vector<int> hold_setpoint;
  std::map<int, std::vector<Eigen::Vector3d>> raw_by_setpoint;  // every unflagged sample
  std::map<int, Eigen::Vector3d> ambient_raw;                   // ambient checks: mean raw reading
  std::size_t n = 0, flagged = 0;
  std::optional<double> drift_p;  // chi-square p of "the ambient checks agree within their noise"
  int drift_degree = 0;           // degree of the drift model removed from the samples (0: none)
  double drift_correction_max_uT = 0;
};

// Whether the ambient checks differ by more than their own noise: the check means against their grand mean,
// each with variance σ²/n (σ² pooled from the samples within the checks), as χ² with 3(K − 1) degrees of
// freedom. A small p says the ambient (or the sensor's offset) drifted during the run.
std::optional<double> drift_significance(const std::map<int, std::vector<Eigen::Vector3d>>& ambient) {
  if (ambient.size() < 2) return std::nullopt;
  double within = 0, within_dof = 0;
  Eigen::Vector3d grand = Eigen::Vector3d::Zero();
  std::vector<std::pair<Eigen::Vector3d, double>> means;
  double total = 0;
  for (const auto& [index, raws] : ambient) {
    if (raws.size() < 2) return std::nullopt;
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (const auto& r : raws) m += r / static_cast<double>(raws.size());
    for (const auto& r : raws) within += (r - m).squaredNorm();
    within_dof += 3.0 * static_cast<double>(raws.size() - 1);
    means.emplace_back(m, static_cast<double>(raws.size()));
    grand += m * static_cast<double>(raws.size());
    total += static_cast<double>(raws.size());
  }
  grand /= total;
  const double sigma2 = within / within_dof;
  if (!(sigma2 > 0)) return std::nullopt;
  double chi2 = 0;
  for (const auto& [m, n] : means) chi2 += (m - grand).squaredNorm() * n / sigma2;
  return calib::chi_square_upper_tail(chi2, 3.0 * static_cast<double>(means.size() - 1));
}

// The ambient drift as the sensor saw it at the ambient checks (coils off), as a smooth function of time: a
// least-squares polynomial of degree ≤ 2 per axis through the check means, held constant outside the checks.
// A smooth model averages the checks' own noise (σ/√n each) instead of passing it on, as interpolating
// check to check would. Its mean over the fit samples is removed, so the fitted offset keeps the ambient of
// the fit window.
class DriftModel {
 public:
  DriftModel(const std::map<int, Eigen::Vector3d>& ambient_raw, const std::map<int, store::SetpointRecord>& sp) {
    std::vector<std::pair<double, Eigen::Vector3d>> checks;
    for (const auto& [index, raw] : ambient_raw) {
      const auto& p = sp.at(index);
      checks.emplace_back(0.5 * (p.t_start_s + p.t_end_s), raw);
    }
    if (checks.size() < 3) return;
    std::sort(checks.begin(), checks.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    t_lo_ = checks.front().first;
    t_hi_ = checks.back().first;
    if (!(t_hi_ > t_lo_)) return;
    degree_ = checks.size() >= 4 ? 2 : 1;
    Eigen::MatrixXd A(static_cast<Eigen::Index>(checks.size()), degree_ + 1);
    Eigen::MatrixXd y(static_cast<Eigen::Index>(checks.size()), 3);
    for (std::size_t k = 0; k < checks.size(); ++k) {
      const double tau = scaled(checks[k].first);
      for (int d = 0; d <= degree_; ++d) A(static_cast<Eigen::Index>(k), d) = std::pow(tau, d);
      y.row(static_cast<Eigen::Index>(k)) = checks[k].second.transpose();
    }
    coefficients_ = A.colPivHouseholderQr().solve(y);
  }
  [[nodiscard]] bool active() const { return degree_ > 0; }
  [[nodiscard]] int degree() const { return degree_; }
  [[nodiscard]] Eigen::Vector3d at(double t) const {
    if (!active()) return Eigen::Vector3d::Zero();
    const double tau = scaled(std::clamp(t, t_lo_, t_hi_));
    Eigen::RowVectorXd basis(degree_ + 1);
    for (int d = 0; d <= degree_; ++d) basis[d] = std::pow(tau, d);
    return (basis * coefficients_).transpose() - reference_;
  }
  void set_reference(const Eigen::Vector3d& r) { reference_ += r; }

 private:
  [[nodiscard]] double scaled(double t) const { return (2 * t - t_lo_ - t_hi_) / (t_hi_ - t_lo_); }
  int degree_ = 0;
  double t_lo_ = 0, t_hi_ = 0;
  Eigen::MatrixXd coefficients_;
  Eigen::Vector3d reference_ = Eigen::Vector3d::Zero();
};

inline constexpr double kDriftSignificance = 1e-3;

SensorData gather(const std::vector<store::SampleRecord>& samples, const std::map<int, store::SetpointRecord>& sp) {
  SensorData d;
  // The ambient checks: mean reading per check, and whether they agree within their noise.
  std::map<int, std::vector<Eigen::Vector3d>> ambient;
  for (const auto& s : samples) {
    const auto p = sp.find(s.setpoint);
    if (s.flags == 0 && p != sp.end() && p->second.role == "ambient") ambient[s.setpoint].push_back(vec(s.field_uT));
  }
  for (const auto& [index, raws] : ambient) {
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (const auto& r : raws) m += r / static_cast<double>(raws.size());
    d.ambient_raw[index] = m;
  }
  d.drift_p = drift_significance(ambient);
  // Corrected only when the checks show a drift beyond their noise: otherwise a correction adds noise.
  const bool drifted = d.drift_p && *d.drift_p < kDriftSignificance;
  DriftModel drift(drifted ? d.ambient_raw : std::map<int, Eigen::Vector3d>{}, sp);
  if (drift.active()) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    std::size_t count = 0;
    for (const auto& s : samples) {
      const auto p = sp.find(s.setpoint);
      if (s.flags == 0 && p != sp.end() && p->second.role == "fit") {
        sum += drift.at(s.t_s);
        ++count;
      }
    }
    if (count) drift.set_reference(sum / static_cast<double>(count));
    d.drift_degree = drift.degree();
  }

  std::vector<Eigen::Vector3d> fr, fc, hr, hc;
  for (const auto& s : samples) {
    ++d.n;
    if (s.flags != 0) {
      ++d.flagged;
      continue;
    }
    const auto it = sp.find(s.setpoint);
    if (it == sp.end()) continue;
    Eigen::Vector3d raw = vec(s.field_uT);
    const Eigen::Vector3d cmd = vec(it->second.commanded_uT);
    if (it->second.role != "ambient" && drift.active()) {
      const Eigen::Vector3d c = drift.at(s.t_s);
      d.drift_correction_max_uT = std::max(d.drift_correction_max_uT, c.norm());
      raw -= c;
    }
    d.raw_by_setpoint[s.setpoint].push_back(raw);
    if (it->second.role == "fit") {
      fr.push_back(raw);
      fc.push_back(cmd);
    } else if (it->second.role == "holdout") {
      hr.push_back(raw);
      hc.push_back(cmd);
      d.hold_setpoint.push_back(s.setpoint);
    }
  }
  auto to_matrix = [](const std::vector<Eigen::Vector3d>& v) {
    calib::Samples m(3, static_cast<Eigen::Index>(v.size()));
    for (std::size_t i = 0; i < v.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = v[i];
    return m;
  };
  d.fit_raw = to_matrix(fr);
  d.fit_cmd = to_matrix(fc);
  d.hold_raw = to_matrix(hr);
  d.hold_cmd = to_matrix(hc);
  return d;
}

calib::Samples apply(const ModelCalibration& m, const calib::Samples& raw) {
  return m.alignment * ((m.Kc * raw).colwise() + m.bc);
}

ModelScores score(const ModelCalibration& m, const calib::Samples& raw, const calib::Samples& cmd) {
  std::vector<double> mag, vecerr, ang;
  const calib::Samples h = apply(m, raw);
  for (Eigen::Index i = 0; i < raw.cols(); ++i) {
    const Eigen::Vector3d a = h.col(i), b = cmd.col(i);
    mag.push_back(a.norm() - b.norm());
    vecerr.push_back((a - b).norm());
    if (b.norm() > 0 && a.norm() > 0)
      ang.push_back(std::acos(std::clamp(a.dot(b) / (a.norm() * b.norm()), -1.0, 1.0)) * kRadToDeg);
  }
  return {error_stats(mag), error_stats(vecerr), error_stats(ang)};
}

ModelCalibration from_scalar(const std::string& name, const calib::Samples& fit_raw, const calib::Samples& fit_cmd,
                             const calib::CalibrationOptions& options) {
  ModelCalibration m;
  m.name = name;
  try {
    const calib::CalibrationResult r = calib::calibrate(fit_raw, options);
    m.ok = true;
    m.Kc = r.Kc;
    m.bc = r.bc;
    m.H0 = r.H0;
    m.sigma_Kc = r.sigma_Kc;
    m.sigma_bc = r.sigma_bc;
    m.residual_rms_uT = r.residual_rms_uT;
    m.predicted_sigma_offset_nT = r.predicted_sigma_offset_nT;
    m.predicted_sigma_scale_ppm = r.predicted_sigma_scale_ppm;
    // A magnitude-only fit cannot see the mounting rotation: align its output with the commanded fields on
    // the fit points (never on the hold-out points) before vector errors are scored.
    m.alignment = calib::best_rotation((m.Kc * fit_raw).colwise() + m.bc, fit_cmd);
  } catch (const calib::CalibrationRefused& e) {
    m.refusal = e.what();
  }
  return m;
}

ModelCalibration from_vector(const calib::Samples& fit_raw, const calib::Samples& fit_cmd) {
  ModelCalibration m;
  m.name = "vector";
  try {
    const calib::VectorCalibration v = calib::fit_vector(fit_raw, fit_cmd);
    m.ok = true;
    m.Kc = v.Kc;
    m.bc = v.bc;
    m.H0 = fit_cmd.colwise().norm().mean();
    m.sigma_Kc = v.sigma_Kc;
    m.sigma_bc = v.sigma_bc;
    m.residual_rms_uT = v.vector_residual_rms_uT;
    m.vector = v;
  } catch (const calib::CalibrationRefused& e) {
    m.refusal = e.what();
  }
  return m;
}

// The sensor's reading model against the true field, and the same seen through the configured cage.
struct SensorTruth {
  Eigen::Matrix3d K_chip, K;
  Eigen::Vector3d b_chip, b;
  std::optional<Eigen::Matrix3d> R;
};

double scale_error_ppm(const ModelCalibration& m, const Eigen::Matrix3d& K) {
  const Eigen::Vector3d s = Eigen::JacobiSVD<Eigen::Matrix3d>(m.Kc * K).singularValues();
  const bool absolute = m.name == "known_magnitude" || m.name == "vector";
  return 1e6 * (absolute ? (s.array() - 1.0).abs().maxCoeff() : (s.maxCoeff() - s.minCoeff()) / s.mean());
}

void compare_with_truth(ModelCalibration& m, const SensorTruth& t) {
  if (!m.ok) return;
  const Eigen::Vector3d centre = -m.Kc.inverse() * m.bc;
  m.truth_scale_error_ppm = scale_error_ppm(m, t.K);
  m.truth_offset_error_nT = 1e3 * (centre - t.b).norm();
  m.chip_scale_error_ppm = scale_error_ppm(m, t.K_chip);
  m.chip_offset_error_nT = 1e3 * (centre - t.b_chip).norm();
  const Eigen::Matrix3d Kc_true = t.K.inverse();
  m.Kc_error = m.alignment * m.Kc - Kc_true;
  m.bc_error_uT = m.alignment * m.bc + Kc_true * t.b;
  if (m.vector && t.R) {
    // The rotation of the effective K (the cage's tiny non-orthogonality included).
    Eigen::Matrix3d R, S;
    calib::polar_decompose(t.K, R, S);
    m.truth_rotation_error_deg = Eigen::AngleAxisd(m.vector->rotation.transpose() * R).angle() * kRadToDeg;
  }
}

Eigen::Vector3d mean_of(const std::vector<Eigen::Vector3d>& v) {
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  for (const auto& x : v) s += x;
  return v.empty() ? s : Eigen::Vector3d(s / static_cast<double>(v.size()));
}

void add_checks(SensorAnalysis& a, const nlohmann::json& t) {
  const std::string model = t.value("model", std::string("vector"));
  const ModelCalibration* m = a.model(model);
  auto check = [&](const char* key, double value, bool lower_is_better) {
    if (!t.contains(key)) return;
    Check c{key, model, value, t.at(key).get<double>(), lower_is_better, false};
    c.pass = std::isfinite(value) && (lower_is_better ? value <= c.threshold : value >= c.threshold);
    a.checks.push_back(c);
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const bool ok = m && m->ok && m->scores.magnitude_uT.n > 0;
  check("magnitude_rms_uT", ok ? m->scores.magnitude_uT.rms : nan, true);
  check("magnitude_p95_uT", ok ? m->scores.magnitude_uT.p95 : nan, true);
  check("vector_rms_uT", ok ? m->scores.vector_uT.rms : nan, true);
  check("vector_p95_uT", ok ? m->scores.vector_uT.p95 : nan, true);
  check("angle_rms_deg", ok ? m->scores.angle_deg.rms : nan, true);
  check("coverage_min", m && m->ok ? m->coverage : nan, false);
  check("drift_max_uT", a.drift_max_uT.value_or(0.0), true);
  check("orbit_rms_uT", a.orbit_error_uT ? a.orbit_error_uT->rms : nan, true);
}

}  // namespace

const ModelCalibration* SensorAnalysis::model(const std::string& model_name) const {
  for (const auto& m : models)
    if (m.name == model_name) return &m;
  return nullptr;
}

ErrorStats error_stats(std::vector<double> values) {
  ErrorStats s;
  s.n = values.size();
  if (values.empty()) return s;
  double sum = 0, sum2 = 0;
  for (double v : values) {
    sum += v;
    sum2 += v * v;
  }
  s.mean = sum / static_cast<double>(s.n);
  s.rms = std::sqrt(sum2 / static_cast<double>(s.n));
  for (double& v : values) v = std::abs(v);
  std::sort(values.begin(), values.end());
  s.max = values.back();
  s.p95 =
      values[std::min(values.size() - 1, static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(s.n))) - 1)];
  return s;
}

RunAnalysis analyse(const store::RunStore& store) {
  RunAnalysis run;
  run.meta = store.all_meta();
  run.setpoints = store.setpoints();
  run.events = store.events();
  std::map<int, store::SetpointRecord> by_index;
  for (const auto& p : run.setpoints) by_index.emplace(p.index, p);
  const auto truth = store.truth();
  const nlohmann::json thresholds =
      run.meta.count("thresholds") ? nlohmann::json::parse(run.meta.at("thresholds")) : nlohmann::json::object();

  std::map<std::string, std::map<int, Eigen::Vector3d>> holdout_means;  // for the sensor comparison
  // The simulated cage against its configuration: B_true = M·B_commanded + offset, with
  // M = C_true·diag(gain)·C_configured⁻¹ and offset = ambient_true − M·ambient_configured (drift left out).
  struct CageTruth {
    Eigen::Matrix3d M;
    Eigen::Vector3d offset_uT;
    double scale_error_ppm;
  };
  std::optional<CageTruth> cage_truth;
  if (const auto it = truth.find("cage"); it != truth.end()) {
    const auto j = nlohmann::json::parse(it->second);
    if (j.contains("configured_coil_matrix_uT_per_A")) {
      const Eigen::Matrix3d C_true = matrix_from_json(j.at("coil_matrix_uT_per_A"));
      const Eigen::Matrix3d C_cfg = matrix_from_json(j.at("configured_coil_matrix_uT_per_A"));
      const Eigen::Vector3d gain = vector_from_json(j.at("supply_gain"));
      const Eigen::Matrix3d M = C_true * gain.asDiagonal() * C_cfg.inverse();
      // The ambient the fit window really had: B_true − M·B_commanded averaged over the fit set points (the
      // simulator records the true field of every dwell); the base ambient when there is no such record.
      Eigen::Vector3d offset =
          vector_from_json(j.at("ambient_base_uT")) - M * vector_from_json(j.at("configured_ambient_uT"));
      const auto true_fields = store.true_fields();
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int count = 0;
      for (const auto& p : run.setpoints)
        if (const auto tf = true_fields.find(p.index); p.role == "fit" && tf != true_fields.end()) {
          sum += vec(tf->second) - M * vec(p.commanded_uT);
          ++count;
        }
      if (count) offset = sum / count;
      const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::Matrix3d>(M).singularValues();
      cage_truth = CageTruth{M, offset, 1e6 * (sv.array() - 1.0).abs().maxCoeff()};
    }
  }
  for (const std::string& name : store.sensors()) {
    SensorAnalysis a;
    a.name = name;
    const SensorData d = gather(store.samples(name), by_index);
    a.n_samples = d.n;
    a.n_flagged = d.flagged;
    a.n_fit = static_cast<std::size_t>(d.fit_raw.cols());
    a.n_holdout = static_cast<std::size_t>(d.hold_raw.cols());
    a.drift_p = d.drift_p;
    a.drift_correction_degree = d.drift_degree;
    a.drift_correction_max_uT = d.drift_correction_max_uT;
    if (d.flagged > 0)
      run.warnings.push_back(name + ": " + std::to_string(d.flagged) +
                             " flagged samples (saturated, stale or late) "
                             "excluded from every fit and score");

    calib::CalibrationOptions diag, full, known;
    diag.model = calib::Model::diagonal;
    diag.compute_coverage = full.compute_coverage = known.compute_coverage = false;
    std::optional<double> hull;
    if (a.n_fit > 0) {
      try {
        hull = calib::hull_volume(d.fit_raw);
      } catch (const calib::CalibrationRefused& e) {
        run.warnings.push_back(name + ": " + e.what());
      }
      const Eigen::ArrayXd mags = d.fit_cmd.colwise().norm().transpose().array();
      known.field_magnitude_uT = mags.mean();
      // The commanded fields are the ones the set currents make, so supply resolution spreads them slightly;
      // only a real spread (several sweep magnitudes) is worth a warning.
      if ((mags - mags.mean()).abs().maxCoeff() > 1e-2 * mags.mean())
        run.warnings.push_back(name +
                               ": the fit points have different commanded magnitudes; known_magnitude uses "
                               "their mean");
      a.models.push_back(from_scalar("diagonal", d.fit_raw, d.fit_cmd, diag));
      a.models.push_back(from_scalar("full", d.fit_raw, d.fit_cmd, full));
      a.models.push_back(from_scalar("known_magnitude", d.fit_raw, d.fit_cmd, known));
      a.models.push_back(from_vector(d.fit_raw, d.fit_cmd));
    } else {
      run.warnings.push_back(name + ": no sphere-sweep fit points: no calibration");
    }

    std::optional<SensorTruth> sensor_truth;
    if (const auto it = truth.find("sensor." + name); it != truth.end()) {
      const auto j = nlohmann::json::parse(it->second);
      SensorTruth t;
      t.K_chip = t.K = matrix_from_json(j.at("K"));
      t.b_chip = t.b = vector_from_json(j.at("b_uT"));
      if (j.contains("rotation")) t.R = matrix_from_json(j.at("rotation"));
      if (j.contains("noise_uT")) a.sim_noise_uT = j.at("noise_uT").get<double>();
      if (cage_truth) {
        t.K = t.K_chip * cage_truth->M;
        t.b = t.K_chip * cage_truth->offset_uT + t.b_chip;
        a.cage_scale_error_ppm = cage_truth->scale_error_ppm;
        a.cage_offset_error_nT = 1e3 * cage_truth->offset_uT.norm();
      }
      sensor_truth = t;
      a.truth_K = t.K;
      a.truth_b_uT = t.b;
    }
    for (auto& m : a.models) {
      if (!m.ok) continue;
      if (hull) m.coverage = calib::coverage_factor(*hull, m.Kc, m.H0);
      if (a.n_holdout > 0) m.scores = score(m, d.hold_raw, d.hold_cmd);
      if (sensor_truth) compare_with_truth(m, *sensor_truth);
    }

    if (const ModelCalibration* v = a.model("vector"); v && v->ok) {
      // Ambient checks (coils off): drift of the calibrated field; orbit replay; per-set-point residuals.
      std::vector<std::pair<double, Eigen::Vector3d>> ambient;
      for (const auto& [index, raw] : d.ambient_raw)
        ambient.emplace_back(by_index.at(index).t_start_s, v->Kc * raw + v->bc);
      for (const auto& [index, raws] : d.raw_by_setpoint) {
        const auto& p = by_index.at(index);
        const Eigen::Vector3d h = v->Kc * mean_of(raws) + v->bc;
        if (p.step_kind == "orbit_replay")
          a.orbit.emplace_back(p.orbit_t_s.value_or(p.t_start_s), vec(p.commanded_uT), h);
        if (p.role == "holdout") {
          a.residual_per_setpoint.emplace_back(index, (h - vec(p.commanded_uT)).norm());
          holdout_means[name][index] = h;
        }
      }
      if (!ambient.empty()) {
        const Eigen::Vector3d first = ambient.front().second;
        double worst = 0;
        for (const auto& [t, h] : ambient) {
          a.ambient_track.emplace_back(t, h);
          worst = std::max(worst, (h - first).norm());
        }
        a.drift_max_uT = worst;
        if (ambient.size() >= 2 && ambient.back().first > ambient.front().first) {
          // Least-squares slope per axis, in µT per hour.
          double tm = 0;
          for (const auto& e : ambient) tm += e.first / static_cast<double>(ambient.size());
          Eigen::Vector3d hm = Eigen::Vector3d::Zero(), num = Eigen::Vector3d::Zero();
          for (const auto& e : ambient) hm += e.second / static_cast<double>(ambient.size());
          double den = 0;
          for (const auto& e : ambient) {
            num += (e.first - tm) * (e.second - hm);
            den += (e.first - tm) * (e.first - tm);
          }
          a.drift_rate_uT_per_h = num / den * 3600.0;
        }
      }
      if (!a.orbit.empty()) {
        std::vector<double> e;
        for (const auto& [t, c, m] : a.orbit) e.push_back((m - c).norm());
        a.orbit_error_uT = error_stats(e);
      }
    }

    const std::string verdict_model =
        thresholds.contains(name) ? thresholds.at(name).value("model", std::string("vector")) : std::string("vector");
    if (const ModelCalibration* m = a.model(verdict_model); m && m->ok && a.n_holdout > 0) {
      const calib::Samples h = apply(*m, d.hold_raw);
      for (Eigen::Index i = 0; i < h.cols(); ++i)
        a.magnitude_residuals_uT.push_back(h.col(i).norm() - d.hold_cmd.col(i).norm());
    }
    if (thresholds.contains(name)) add_checks(a, thresholds.at(name));
    a.verdict = a.checks.empty()
                    ? "no thresholds"
                    : (std::all_of(a.checks.begin(), a.checks.end(), [](const Check& c) { return c.pass; }) ? "pass"
                                                                                                            : "fail");
    run.sensors.push_back(std::move(a));
  }

  if (holdout_means.size() == 2) {
    const auto& a = holdout_means.begin()->second;
    const auto& b = std::next(holdout_means.begin())->second;
    std::vector<double> diff;
    for (const auto& [index, h] : a)
      if (const auto it = b.find(index); it != b.end()) diff.push_back((h - it->second).norm());
    if (!diff.empty()) run.sensors_compared_uT = error_stats(diff);
  }

  const std::string status = run.meta.count("status") ? run.meta.at("status") : "unknown";
  const bool any_fail = std::any_of(run.sensors.begin(), run.sensors.end(),
                                    [](const SensorAnalysis& s) { return s.verdict == "fail"; });
  const bool all_pass =
      !run.sensors.empty() && std::all_of(run.sensors.begin(), run.sensors.end(),
                                          [](const SensorAnalysis& s) { return s.verdict == "pass"; });
  run.verdict = status != "complete" ? "incomplete" : any_fail ? "fail" : all_pass ? "pass" : "no thresholds";
  return run;
}

}  // namespace hh::reports
