#pragma once
// How `harness calibrate` shows a result: the JSON contract (docs/commands.md, "harness calibrate") and the
// readable summary laid out like the result table of Hu et al. 2019.
#include <string>

#include <nlohmann/json.hpp>

#include "calib/types.hpp"

namespace hh::cli {

// Exactly the keys of the contract: model, n_samples, n_used, outliers, Kc, bc, H0, coverage,
// residual_rms_uT, residual_max_uT, sigma_Kc, sigma_bc, predicted_sigma_offset_nT, predicted_sigma_scale_ppm,
// chi2_p, selection, warnings — plus selected_model, known_magnitude, sigma_H0, centre_uT, semi_axes_uT,
// predicted_noise_uT, iterations.
[[nodiscard]] nlohmann::json calibration_json(const calib::CalibrationResult& r);

[[nodiscard]] std::string calibration_summary(const calib::CalibrationResult& r, const std::string& source);

[[nodiscard]] nlohmann::json to_json(const Eigen::Matrix3d& m);
[[nodiscard]] nlohmann::json to_json(const Eigen::Vector3d& v);

}  // namespace hh::cli
