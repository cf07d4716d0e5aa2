#include "harness/calibration_output.hpp"

#include <fmt/format.h>

namespace hh::cli {

nlohmann::json to_json(const Eigen::Matrix3d& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2)});
  return rows;
}

nlohmann::json to_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json calibration_json(const calib::CalibrationResult& r) {
  nlohmann::json j;
  j["model"] = calib::to_string(r.model);
  j["selected_model"] = calib::to_string(r.fitted_model);
  j["known_magnitude"] = r.known_magnitude;
  j["n_samples"] = r.n_samples;
  j["n_used"] = r.n_used;
  j["outliers"] = r.outliers;
  j["Kc"] = to_json(r.Kc);
  j["bc"] = to_json(r.bc);
  j["H0"] = r.H0;
  j["coverage"] = r.coverage ? nlohmann::json(*r.coverage) : nlohmann::json(nullptr);
  j["residual_rms_uT"] = r.residual_rms_uT;
  j["residual_max_uT"] = r.residual_max_uT;
  j["sigma_Kc"] = to_json(r.sigma_Kc);
  j["sigma_bc"] = to_json(r.sigma_bc);
  j["sigma_H0"] = r.sigma_H0;
  j["predicted_sigma_offset_nT"] = to_json(r.predicted_sigma_offset_nT);
  j["predicted_sigma_scale_ppm"] = to_json(r.predicted_sigma_scale_ppm);
  j["predicted_noise_uT"] = r.predicted_noise_uT;
  j["chi2_p"] = r.chi2_p ? nlohmann::json(*r.chi2_p) : nlohmann::json(nullptr);
  j["selection"] = r.selection ? nlohmann::json(*r.selection) : nlohmann::json(nullptr);
  j["warnings"] = r.warnings;
  j["centre_uT"] = to_json(r.centre_uT);
  j["semi_axes_uT"] = to_json(r.semi_axes_uT);
  j["iterations"] = r.iterations;
  return j;
}

std::string calibration_summary(const calib::CalibrationResult& r, const std::string& source) {
  std::string out;
  auto line = [&out](const std::string& s) { out += s + "\n"; };
  const char* how = r.fitted_model == calib::Model::diagonal && r.iterations == 0
                        ? "Hu et al. 2019 equations, unrefined"
                        : "refined on |Kc·raw + bc| − H0";
  line(fmt::format("Calibration of {} — model {}{} ({}; {} of {} samples used)", source, calib::to_string(r.model),
                   r.model == calib::Model::automatic ? fmt::format(" → {}", calib::to_string(r.fitted_model)) : "",
                   how, r.n_used, r.n_samples));
  line("");
  line("         Kc                                   bc (µT)");
  for (int i = 0; i < 3; ++i)
    line(fmt::format("  [ {:>10.6f} {:>10.6f} {:>10.6f} ]      [ {:>10.4f} ]", r.Kc(i, 0), r.Kc(i, 1), r.Kc(i, 2),
                     r.bc[i]));
  line("");
  line(fmt::format("  H0 = {:.4f} µT{}{}", r.H0,
                   r.known_magnitude ? " (given)" : fmt::format(" ± {:.4f} (mean semi-axis)", r.sigma_H0),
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
