// SPDX-License-Identifier: MIT
#include "harness/calibration_output.hpp"

#include <fmt/format.h>

namespace hh::cli {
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
