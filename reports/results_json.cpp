#include "reports/results_json.hpp"

#include <cmath>

#include <Eigen/LU>

namespace hh::reports {
namespace {

nlohmann::json j3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
nlohmann::json j33(const Eigen::Matrix3d& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2)});
  return rows;
}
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

nlohmann::json meta_value(const RunAnalysis& run, const char* key) {
  const auto it = run.meta.find(key);
  return it == run.meta.end() ? nlohmann::json(nullptr) : nlohmann::json(it->second);
}

}  // namespace

nlohmann::json results_json(const RunAnalysis& run) {
  nlohmann::json j;
  j["schema"] = kResultsSchema;
  auto& r = j["run"];
  for (const char* key : {"status", "scenario_name", "scenario_path", "scenario_sha256", "cage_path", "cage_sha256",
                          "software_version", "git_revision", "magnetic_model", "magnetic_model_epoch", "started_utc",
                          "ended_utc", "mode", "seed", "sim_config_sha256"})
    r[key] = meta_value(run, key);
  r["scenario"] = meta_value(run, "scenario_name");
  r["setpoints_committed"] = run.setpoints.size();
  r["setpoints_planned"] = run.meta.count("setpoints_planned")
                               ? nlohmann::json(std::stoi(run.meta.at("setpoints_planned")))
                               : nlohmann::json(nullptr);
  r["verdict"] = run.verdict;

  nlohmann::json& sensors = j["sensors"];
  sensors = nlohmann::json::object();
  for (const auto& s : run.sensors) {
    nlohmann::json& o = sensors[s.name];
    o["n_samples"] = s.n_samples;
    o["n_flagged"] = s.n_flagged;
    o["n_fit"] = s.n_fit;
    o["n_holdout"] = s.n_holdout;
    o["calibration"] = nlohmann::json::object();
    o["scores"] = nlohmann::json::object();
    for (const auto& m : s.models) {
      nlohmann::json& c = o["calibration"][m.name];
      if (!m.ok) {
        c["refused"] = m.refusal;
        continue;
      }
      c["Kc"] = j33(m.Kc);
      c["bc"] = j3(m.bc);
      c["H0"] = m.H0;
      c["coverage"] = m.coverage;
      c["sigma_Kc"] = j33(m.sigma_Kc);
      c["sigma_bc"] = j3(m.sigma_bc);
      c["residual_rms_uT"] = m.residual_rms_uT;
      if (m.name != "vector") {
        c["predicted_sigma_offset_nT"] = j3(m.predicted_sigma_offset_nT);
        c["predicted_sigma_scale_ppm"] = j3(m.predicted_sigma_scale_ppm);
        c["alignment_rotation"] = j33(m.alignment);
      }
      if (m.vector) {
        c["K"] = j33(m.vector->K);
        c["b_uT"] = j3(m.vector->b);
        c["mounting_rotation"] = j33(m.vector->rotation);
        c["mounting_rotation_angle_deg"] = m.vector->rotation_angle_deg;
        c["sigma_rotation_vector_deg"] = j3(m.vector->sigma_rotation_vector_deg);
      }
      nlohmann::json& sc = o["scores"][m.name];
      put_stats(sc, "magnitude", "uT", m.scores.magnitude_uT);
      put_stats(sc, "vector", "uT", m.scores.vector_uT);
      put_stats(sc, "angle", "deg", m.scores.angle_deg);
      sc["n"] = m.scores.magnitude_uT.n;
      if (m.truth_scale_error_ppm) {
        nlohmann::json& t = o["truth_errors"][m.name];
        t["scale_error_ppm"] = *m.truth_scale_error_ppm;
        t["offset_error_nT"] = optional_json(m.truth_offset_error_nT);
        t["rotation_error_deg"] = optional_json(m.truth_rotation_error_deg);
        t["chip_scale_error_ppm"] = optional_json(m.chip_scale_error_ppm);
        t["chip_offset_error_nT"] = optional_json(m.chip_offset_error_nT);
        if (m.Kc_error) t["Kc_error"] = j33(*m.Kc_error);
        if (m.bc_error_uT) t["bc_error_uT"] = j3(*m.bc_error_uT);
      }
    }
    o["sim_noise_uT"] = optional_json(s.sim_noise_uT);
    if (s.truth_K) {
      // The ideal calibration of this run: Kc = K⁻¹, bc = −K⁻¹·b of the sensor seen through the cage.
      const Eigen::Matrix3d Kc = s.truth_K->inverse();
      o["sim_truth"] = {
          {"K", j33(*s.truth_K)}, {"b_uT", j3(*s.truth_b_uT)}, {"Kc", j33(Kc)}, {"bc", j3(-Kc * *s.truth_b_uT)}};
    } else {
      o["sim_truth"] = nullptr;
    }
    o["sim_cage_scale_error_ppm"] = optional_json(s.cage_scale_error_ppm);
    o["sim_cage_offset_error_nT"] = optional_json(s.cage_offset_error_nT);
    o["drift"] = {{"max_uT", optional_json(s.drift_max_uT)},
                  {"rate_uT_per_h", s.drift_rate_uT_per_h ? j3(*s.drift_rate_uT_per_h) : nlohmann::json(nullptr)},
                  {"ambient_checks", s.ambient_track.size()},
                  {"checks_agree_p", optional_json(s.drift_p)},
                  {"correction_degree", s.drift_correction_degree},
                  {"correction_max_uT", s.drift_correction_max_uT}};
    if (s.orbit_error_uT) {
      o["orbit"] = nlohmann::json::object();
      put_stats(o["orbit"], "vector", "uT", *s.orbit_error_uT);
      o["orbit"]["setpoints"] = s.orbit.size();
    } else {
      o["orbit"] = nullptr;
    }
    o["checks"] = nlohmann::json::array();
    for (const auto& c : s.checks)
      o["checks"].push_back({{"name", c.name},
                             {"model", c.model},
                             {"value", number_or_null(c.value)},
                             {"threshold", c.threshold},
                             {"pass", c.pass}});
    o["verdict"] = s.verdict;
  }
  if (run.sensors_compared_uT) {
    j["sensors_compared"] = nlohmann::json::object();
    put_stats(j["sensors_compared"], "vector", "uT", *run.sensors_compared_uT);
    j["sensors_compared"]["setpoints"] = run.sensors_compared_uT->n;
  } else {
    j["sensors_compared"] = nullptr;
  }
  j["warnings"] = run.warnings;
  return j;
}

}  // namespace hh::reports
