// SPDX-License-Identifier: MIT
#include "harness/calibration_output.hpp"

#include <chrono>

#include <fmt/format.h>

#include "calib_io/input_bytes.hpp"
#include "common/eigen_json.hpp"
#include "common/sha256.hpp"
#include "common/time_format.hpp"
#include "common/version.hpp"

namespace hh::cli {
namespace {

void add_provenance(nlohmann::json& j, const CalibrationInput& input) {
  j["schema_version"] = kCalibrationSchemaVersion;
  j["software_version"] = std::string(version_number());
  j["git_revision"] = std::string(git_revision());
  j["created_utc"] = utc_iso8601(std::chrono::system_clock::now());
  // Standard input is gone once read, and samples handed over in memory (the Python module) have no file:
  // no hash then (and nothing read again).
  nlohmann::json sha256(nullptr);
  if (!input.path.empty())
    sha256 = input.sha256 ? *input.sha256 : sha256_hex(calib_io::InputBytes(input.path).text());
  j["input"] = {{"file", input.source}, {"sha256", sha256}, {"columns", input.raw_columns}};
  if (input.sensor) j["input"]["sensor"] = *input.sensor;
  if (input.sensor || input.flagged_rows)
    j["input"]["rows_left_out"] = {{"other_sensors", input.other_sensor_rows}, {"flagged", input.flagged_rows}};
}

}  // namespace

nlohmann::json calibration_json(const calib::CalibrationResult& r, const CalibrationInput& input) {
  nlohmann::json j;
  j["model"] = to_string(r.model);
  j["selected_model"] = to_string(r.fitted_model);
  j["known_magnitude"] = r.known_magnitude;
  j["n_samples"] = r.n_samples;
  j["n_used"] = r.n_used;
  j["outliers"] = r.outliers;
  j["Kc"] = json_of(r.Kc);
  j["bc"] = json_of(r.bc);
  j["H0"] = r.H0;
  j["coverage"] = r.coverage ? nlohmann::json(*r.coverage) : nlohmann::json(nullptr);
  j["residual_rms_uT"] = r.residual_rms_uT;
  j["residual_max_uT"] = r.residual_max_uT;
  j["sigma_Kc"] = json_of(r.sigma_Kc);
  j["sigma_bc"] = json_of(r.sigma_bc);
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
  nlohmann::json j;
  j["model"] = to_string(Model::vector);
  j["n_samples"] = v.n_samples;
  j["n_used"] = v.n_used;
  j["outliers"] = v.outliers;
  j["Kc"] = json_of(v.Kc);
  j["bc"] = json_of(v.bc);
  j["sigma_Kc"] = json_of(v.sigma_Kc);
  j["sigma_bc"] = json_of(v.sigma_bc);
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
  nlohmann::json j;
  j["model"] = to_string(Model::vector);
  j["n_samples"] = t.n_samples;
  j["n_used"] = t.n_used;
  j["outliers"] = t.outliers;
  j["Kc"] = json_of(t.Kc);
  j["bc"] = json_of(t.bc);
  j["sigma_Kc"] = json_of(t.sigma_Kc);
  j["sigma_bc"] = json_of(t.sigma_bc);
  j["reference_temperature_C"] = t.reference_temperature_C;
  j["temperature_spread_C"] = t.temperature_spread_C;
  j["Kc_per_C"] = json_of(t.Kc_per_C);
  j["bc_per_C"] = json_of(t.bc_per_C);
  j["sigma_Kc_per_C"] = json_of(t.sigma_Kc_per_C);
  j["sigma_bc_per_C"] = json_of(t.sigma_bc_per_C);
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
        {"coupling_uT_per_A", json_of(ch.coupling_uT_per_A)},
        {"sigma", json_of(ch.sigma_coupling_uT_per_A)},
        {"covariance", json_of(ch.covariance_coupling)},
        {"remanence_uT", ch.remanence_uT ? json_of(*ch.remanence_uT) : nlohmann::json(nullptr)},
        {"sigma_remanence_uT", ch.remanence_uT ? json_of(ch.sigma_remanence_uT) : nlohmann::json(nullptr)},
        {"linearity_chi2", optional(ch.linearity_chi2)},
        {"linearity_dof", ch.linearity_dof},
        {"linearity_chi2_p", optional(ch.linearity_chi2_p)},
        {"max_current_A", ch.max_current_A},
        {"field_at_max_uT", json_of(ch.field_at_max_uT)},
        {"zero_tolerance_A", ch.zero_tolerance_A}};
  }
  j["calibration_given"] = f.calibration_given;
  j["disturbance_columns"] = names;
  j["disturbances"] = channels;
  j["noise_sigma_uT"] = f.noise_sigma_uT;
  j["noise_given"] = f.noise_given;
  j["chi2_p"] = optional(f.chi2_p);
  j["warnings"] = f.warnings;
  return j;
}

namespace {

void matrix_lines(std::string& out, const char* title, const Eigen::Matrix3d& K, const Eigen::Vector3d& b,
                  const Eigen::Matrix3d& sK, const Eigen::Vector3d& sb) {
  out += fmt::format("  {}\n", title);
  for (int i = 0; i < 3; ++i)
    out += fmt::format(
        "  [ {:>10.6f} {:>10.6f} {:>10.6f} ]  [ {:>10.4f} ]    σ [ {:>8.1e} {:>8.1e} {:>8.1e} ] [ {:>8.1e} ]\n",
        K(i, 0), K(i, 1), K(i, 2), b[i], sK(i, 0), sK(i, 1), sK(i, 2), sb[i]);
}

}  // namespace

std::string vector_calibration_summary(const calib::VectorCalibration& v, const std::string& source) {
  std::string out = fmt::format(
      "Vector calibration of {} — raw = K·B + b against the reference columns ({} of {} samples used)\n\n", source,
      v.n_used, v.n_samples);
  matrix_lines(out, "Kc                                    bc (µT)", v.Kc, v.bc, v.sigma_Kc, v.sigma_bc);
  out += fmt::format("\n  mounting rotation {:.4f}° (σ of the rotation vector ({:.4f}, {:.4f}, {:.4f})°)\n",
                     v.rotation_angle_deg, v.sigma_rotation_vector_deg.x(), v.sigma_rotation_vector_deg.y(),
                     v.sigma_rotation_vector_deg.z());
  out += fmt::format("  residual |Kc·raw + bc − B|: RMS {:.5f} µT; per raw axis ({:.5f}, {:.5f}, {:.5f}) µT\n",
                     v.vector_residual_rms_uT, v.residual_rms_uT.x(), v.residual_rms_uT.y(), v.residual_rms_uT.z());
  if (!v.outliers.empty()) out += fmt::format("  outliers excluded: {}\n", v.outliers.size());
  return out;
}

std::string disturbance_calibration_summary(const calib::DisturbanceFit& f, const std::string& source) {
  std::string out = vector_calibration_summary(f.calibration, source);
  out += fmt::format(
      "\n  On-board disturbances — raw = K·B + b + Σ m·i + Σ r·s, raw frame; σ from noise {:.4f} µT ({})\n",
      f.noise_sigma_uT, f.noise_given ? "given" : "the residual");
  out +=
      "  channel            m (µT/A)                        σ                      remanence r (µT)          "
      "linearity p  field at max (µT)\n";
  for (const auto& ch : f.channels) {
    const std::string rem =
        ch.remanence_uT ? fmt::format("({:>6.3f} {:>6.3f} {:>6.3f}) ±{:.3f}", ch.remanence_uT->x(),
                                      ch.remanence_uT->y(), ch.remanence_uT->z(), ch.sigma_remanence_uT.maxCoeff())
                        : std::string("not fitted");
    out += fmt::format(
        "  {:<12} ({:>8.3f} {:>8.3f} {:>8.3f})  ({:.2e} {:.2e} {:.2e})  {:<26} {:<11} {:.3f} at {:.4g} A\n", ch.name,
        ch.coupling_uT_per_A.x(), ch.coupling_uT_per_A.y(), ch.coupling_uT_per_A.z(), ch.sigma_coupling_uT_per_A.x(),
        ch.sigma_coupling_uT_per_A.y(), ch.sigma_coupling_uT_per_A.z(), rem,
        ch.linearity_chi2_p ? fmt::format("{:.3g}", *ch.linearity_chi2_p) : std::string("—"),
        ch.field_at_max_uT.norm(), ch.max_current_A);
  }
  if (f.chi2_p) out += fmt::format("  χ² of the whole model with the given noise: p = {:.3g}\n", *f.chi2_p);
  for (const auto& w : f.warnings) out += "  warning: " + w + "\n";
  return out;
}

std::string temperature_calibration_summary(const calib::TemperatureCalibration& t, const std::string& source) {
  std::string out = fmt::format(
      "Vector calibration of {} with temperature terms — h = (Kc + ΔT·Kc_per_C)·raw + bc + ΔT·bc_per_C, "
      "ΔT = T − {:.3f} °C ({} of {} samples used, temperature spread {:.3f} °C)\n\n",
      source, t.reference_temperature_C, t.n_used, t.n_samples, t.temperature_spread_C);
  matrix_lines(out, "Kc                                    bc (µT)", t.Kc, t.bc, t.sigma_Kc, t.sigma_bc);
  out += "\n";
  matrix_lines(out, "Kc_per_C (1/°C)                       bc_per_C (µT/°C)", t.Kc_per_C, t.bc_per_C,
               t.sigma_Kc_per_C, t.sigma_bc_per_C);
  out += fmt::format("\n  residual |h − B|: RMS {:.5f} µT\n", t.vector_residual_rms_uT);
  if (!t.outliers.empty()) out += fmt::format("  outliers excluded: {}\n", t.outliers.size());
  return out;
}

std::string calibration_summary(const calib::CalibrationResult& r, const std::string& source) {
  std::string out;
  auto line = [&out](const std::string& s) { out += s + "\n"; };
  const char* how = r.fitted_model == Model::diagonal && r.iterations == 0 ? "Hu et al. 2019 equations, unrefined"
                                                                           : "refined on |Kc·raw + bc| − H0";
  line(fmt::format("Calibration of {} — model {}{} ({}; {} of {} samples used)", source, to_string(r.model),
                   r.model == Model::automatic ? fmt::format(" → {}", to_string(r.fitted_model)) : "", how, r.n_used,
                   r.n_samples));
  line("");
  line("         Kc                                   bc (µT)");
  for (int i = 0; i < 3; ++i)
    line(fmt::format("  [ {:>10.6f} {:>10.6f} {:>10.6f} ]      [ {:>10.4f} ]", r.Kc(i, 0), r.Kc(i, 1), r.Kc(i, 2),
                     r.bc[i]));
  line("");
  line(fmt::format("  H0 = {:.4f} µT{}{}", r.H0,
                   r.per_sample_magnitude ? " (mean of the per-sample magnitudes)"
                   : r.known_magnitude    ? " (given)"
                                          : fmt::format(" ± {:.4f} (mean semi-axis)", r.sigma_H0),
                   r.coverage ? fmt::format("      coverage = {:.4f}", *r.coverage) : ""));
  line(fmt::format("  hard-iron centre (µT) = ({:.4f}, {:.4f}, {:.4f}); semi-axes (µT) = ({:.4f}, {:.4f}, {:.4f})",
                   r.centre_uT.x(), r.centre_uT.y(), r.centre_uT.z(), r.semi_axes_uT.x(), r.semi_axes_uT.y(),
                   r.semi_axes_uT.z()));
  line("");
  line("  1σ uncertainties (from the Jacobian and the residual variance)");
  for (int i = 0; i < 3; ++i)
    line(fmt::format("  σKc [ {:>10.2e} {:>10.2e} {:>10.2e} ]   σbc [ {:>9.2e} ] µT", r.sigma_Kc(i, 0),
                     r.sigma_Kc(i, 1), r.sigma_Kc(i, 2), r.sigma_bc[i]));
  line("");
  line(fmt::format("  residual |Kc·raw + bc| − H0: RMS {:.5f} µT, max {:.5f} µT", r.residual_rms_uT,
                   r.residual_max_uT));
  line(fmt::format(
      "  predicted σ at {:.4f} µT noise: offsets ({:.2f}, {:.2f}, {:.2f}) nT; scales ({:.1f}, {:.1f}, {:.1f}) ppm{}",
      r.predicted_noise_uT, r.predicted_sigma_offset_nT.x(), r.predicted_sigma_offset_nT.y(),
      r.predicted_sigma_offset_nT.z(), r.predicted_sigma_scale_ppm.x(), r.predicted_sigma_scale_ppm.y(),
      r.predicted_sigma_scale_ppm.z(), r.known_magnitude ? "" : " (relative to their mean)"));
  if (r.chi2_p) line(fmt::format("  adequacy: chi-square p = {:.4g}", *r.chi2_p));
  if (!r.outliers.empty()) line(fmt::format("  outliers excluded: {}", r.outliers.size()));
  if (r.selection) line(fmt::format("  selection: {}", *r.selection));
  for (const auto& w : r.warnings) line(fmt::format("  warning: {}", w));
  return out;
}

}  // namespace hh::cli
