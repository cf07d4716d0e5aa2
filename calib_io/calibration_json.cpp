// SPDX-License-Identifier: MIT
#include "calib_io/calibration_json.hpp"

#include <chrono>

#include "calib_io/input_bytes.hpp"
#include "common/eigen_json.hpp"
#include "common/sha256.hpp"
#include "common/time_format.hpp"
#include "common/version.hpp"

namespace hh::calib_io {
namespace {

namespace key = calibration_key;

void add_provenance(nlohmann::json& j, const CalibrationInput& input) {
  j["schema_version"] = kCalibrationSchemaVersion;
  j[key::software_version] = std::string(version_number());
  j[key::git_revision] = std::string(git_revision());
  j[key::created_utc] = utc_iso8601(std::chrono::system_clock::now());
  // Standard input is gone once read, and samples handed over in memory (the Python module) have no file:
  // no hash then (and nothing read again).
  nlohmann::json sha256(nullptr);
  if (!input.path.empty())
    sha256 = input.sha256 ? *input.sha256 : sha256_hex(calib_io::InputBytes(input.path).text());
  j[key::input] = {{key::input_file, input.source}, {key::input_sha256, sha256}, {"columns", input.raw_columns}};
  if (input.sensor) j[key::input]["sensor"] = *input.sensor;
  if (input.sensor || input.flagged_rows)
    j[key::input]["rows_left_out"] = {{"other_sensors", input.other_sensor_rows}, {"flagged", input.flagged_rows}};
}

// What a vector fit and a temperature fit write alike (model vector): the counts, Kc, bc and their σ.
template <class Fit>
nlohmann::json vector_model_json(const Fit& f) {
  nlohmann::json j;
  j[key::model] = to_string(Model::vector);
  j["n_samples"] = f.n_samples;
  j["n_used"] = f.n_used;
  j["outliers"] = f.outliers;
  j[key::Kc] = json_of(f.Kc);
  j[key::bc] = json_of(f.bc);
  j[key::sigma_Kc] = json_of(f.sigma_Kc);
  j[key::sigma_bc] = json_of(f.sigma_bc);
  return j;
}

}  // namespace

nlohmann::json calibration_json(const calib::CalibrationResult& r, const CalibrationInput& input) {
  nlohmann::json j;
  j[key::model] = to_string(r.model);
  j["selected_model"] = to_string(r.fitted_model);
  j["known_magnitude"] = r.known_magnitude;
  j["n_samples"] = r.n_samples;
  j["n_used"] = r.n_used;
  j["outliers"] = r.outliers;
  j[key::Kc] = json_of(r.Kc);
  j[key::bc] = json_of(r.bc);
  j["H0"] = r.H0;
  j["coverage"] = r.coverage ? nlohmann::json(*r.coverage) : nlohmann::json(nullptr);
  j["residual_rms_uT"] = r.residual_rms_uT;
  j["residual_max_uT"] = r.residual_max_uT;
  j[key::sigma_Kc] = json_of(r.sigma_Kc);
  j[key::sigma_bc] = json_of(r.sigma_bc);
  j["sigma_H0"] = r.sigma_H0;
  j["predicted_sigma_offset_nT"] = json_of(r.predicted_sigma_offset_nT);
  j["predicted_sigma_scale_ppm"] = json_of(r.predicted_sigma_scale_ppm);
  j["predicted_noise_uT"] = r.predicted_noise_uT;
  j["chi2_p"] = r.chi2_p ? nlohmann::json(*r.chi2_p) : nlohmann::json(nullptr);
  j["selection"] = r.selection ? nlohmann::json(*r.selection) : nlohmann::json(nullptr);
  j["warnings"] = r.warnings;
  j["centre_uT"] = json_of(r.centre_uT);
  j["semi_axes_uT"] = json_of(r.semi_axes_uT);
  j["iterations"] = r.iterations;
  j["per_sample_magnitude"] = r.per_sample_magnitude;
  add_provenance(j, input);
  return j;
}

nlohmann::json vector_calibration_json(const calib::VectorCalibration& v, const CalibrationInput& input) {
  nlohmann::json j = vector_model_json(v);
  j["K"] = json_of(v.K);
  j["b_uT"] = json_of(v.b);
  j["sigma_K"] = json_of(v.sigma_K);
  j["sigma_b_uT"] = json_of(v.sigma_b);
  j["mounting_rotation"] = json_of(v.rotation);
  j["mounting_rotation_angle_deg"] = v.rotation_angle_deg;
  j["sigma_rotation_vector_deg"] = json_of(v.sigma_rotation_vector_deg);
  j["residual_rms_uT"] = v.vector_residual_rms_uT;
  j["residual_rms_per_axis_uT"] = json_of(v.residual_rms_uT);
  add_provenance(j, input);
  return j;
}

nlohmann::json temperature_calibration_json(const calib::TemperatureCalibration& t, const CalibrationInput& input) {
  nlohmann::json j = vector_model_json(t);
  j[key::reference_temperature_C] = t.reference_temperature_C;
  j["temperature_spread_C"] = t.temperature_spread_C;
  j[key::Kc_per_C] = json_of(t.Kc_per_C);
  j[key::bc_per_C] = json_of(t.bc_per_C);
  j[key::sigma_Kc_per_C] = json_of(t.sigma_Kc_per_C);
  j[key::sigma_bc_per_C] = json_of(t.sigma_bc_per_C);
  j["residual_rms_uT"] = t.vector_residual_rms_uT;
  add_provenance(j, input);
  return j;
}

nlohmann::json disturbance_calibration_json(const calib::DisturbanceFit& f, const CalibrationInput& input) {
  nlohmann::json j = vector_calibration_json(f.calibration, input);
  auto optional = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
  nlohmann::json names = nlohmann::json::array(), channels = nlohmann::json::object();
  for (const auto& ch : f.channels) {
    names.push_back(ch.name);
    channels[ch.name] = {
        {key::coupling_uT_per_A, json_of(ch.coupling_uT_per_A)},
        {key::sigma, json_of(ch.sigma_coupling_uT_per_A)},
        {key::covariance, json_of(ch.covariance_coupling)},
        {key::remanence_uT, ch.remanence_uT ? json_of(*ch.remanence_uT) : nlohmann::json(nullptr)},
        {key::sigma_remanence_uT, ch.remanence_uT ? json_of(ch.sigma_remanence_uT) : nlohmann::json(nullptr)},
        {key::linearity_chi2, optional(ch.linearity_chi2)},
        {key::linearity_dof, ch.linearity_dof},
        {key::linearity_chi2_p, optional(ch.linearity_chi2_p)},
        {key::max_current_A, ch.max_current_A},
        {key::field_at_max_uT, json_of(ch.field_at_max_uT)},
        {key::zero_tolerance_A, ch.zero_tolerance_A}};
  }
  j[key::calibration_given] = f.calibration_given;
  j[key::disturbance_columns] = names;
  j[key::disturbances] = channels;
  j[key::noise_sigma_uT] = f.noise_sigma_uT;
  j[key::noise_given] = f.noise_given;
  j["chi2_p"] = optional(f.chi2_p);
  j["warnings"] = f.warnings;
  return j;
}

nlohmann::json export_json(const LoadedCalibration& c, const std::string& exported_utc) {
  nlohmann::json j;
  j["schema"] = "helmholtz-harness-calibration";
  j["schema_version"] = kExportSchemaVersion;
  j[key::model] = c.model_text();
  j["equation"] =
      c.temperature ? "h = (Kc + dT*Kc_per_C)*raw + bc + dT*bc_per_C, dT = T - reference_C" : "h = Kc*raw + bc";
  j["units"] = {{"raw", "uT"}, {"h", "uT"}, {key::Kc, "1"}, {key::bc, "uT"}};
  j[key::Kc] = json_of(c.Kc);
  j[key::bc] = json_of(c.bc);
  j[key::sigma_Kc] = json_of(c.sigma_Kc);
  j[key::sigma_bc] = json_of(c.sigma_bc);
  if (c.temperature) {
    j["units"]["temperature"] = "degC";
    j[key::temperature] = {{key::reference_C, c.temperature->reference_C},
                           {key::Kc_per_C, json_of(c.temperature->Kc_per_C)},
                           {key::bc_per_C, json_of(c.temperature->bc_per_C)},
                           {key::sigma_Kc_per_C, json_of(c.temperature->sigma_Kc_per_C)},
                           {key::sigma_bc_per_C, json_of(c.temperature->sigma_bc_per_C)}};
  }
  if (!c.disturbances.empty()) {
    j["equation"] = j["equation"].get<std::string>() +
                    ", raw less sum m*i + sum r*s (disturbances, raw frame; docs/calibrate.md)";
    j["units"]["current"] = "A";
    nlohmann::json names = nlohmann::json::array(), terms = nlohmann::json::object();
    for (const auto& d : c.disturbances) {
      names.push_back(d.name);
      terms[d.name] = {{key::coupling_uT_per_A, json_of(d.coupling_uT_per_A)},
                       {key::sigma, json_of(d.sigma_uT_per_A)},
                       {key::remanence_uT, d.remanence_uT ? json_of(*d.remanence_uT) : nlohmann::json(nullptr)},
                       {key::sigma_remanence_uT, json_of(d.sigma_remanence_uT)},
                       {key::zero_tolerance_A, d.zero_tolerance_A}};
    }
    j[key::disturbance_columns] = names;
    j[key::disturbances] = terms;
  }
  j[key::provenance] = c.provenance.is_object() ? c.provenance : nlohmann::json::object();
  j[key::provenance]["calibration_file"] = c.source;
  j[key::provenance]["calibration_sha256"] = c.file_sha256;
  j[key::provenance]["exported_utc"] = exported_utc;
  return j;
}

}  // namespace hh::calib_io
