// SPDX-License-Identifier: MIT
#pragma once
// How `harness calibrate` shows a result: the JSON contract (docs/commands.md, "harness calibrate") and the
// readable summary laid out like the result table of Hu et al. 2019.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calib/disturbance_fit.hpp"
#include "calib/temperature_vector_fit.hpp"
#include "calib/types.hpp"
#include "calib/vector_fit.hpp"

namespace hh::cli {

// Where the samples came from, for the provenance block of the JSON.
struct CalibrationInput {
  std::string source;                    // file name, or "stdin"
  std::string path;                      // the file to hash ("" for standard input)
  std::vector<std::string> raw_columns;  // the columns read as x, y, z
  // The file's SHA-256 when the caller has it (hashed while the fit runs); otherwise it is hashed here.
  std::optional<std::string> sha256;
  // The rows read, when the file names sensors or flags them (calib_io/row_selection.hpp): input.sensor and
  // input.rows_left_out {other_sensors, flagged} in the JSON.
  std::optional<std::string> sensor;
  std::size_t other_sensor_rows = 0;
  std::size_t flagged_rows = 0;
};

// Version of the calibration JSON layout (docs/calibrate.md); bumped when a key changes meaning.
inline constexpr int kCalibrationSchemaVersion = 1;

// Exactly the keys of the contract: model, n_samples, n_used, outliers, Kc, bc, H0, coverage,
// residual_rms_uT, residual_max_uT, sigma_Kc, sigma_bc, predicted_sigma_offset_nT, predicted_sigma_scale_ppm,
// chi2_p, selection, warnings — plus selected_model, known_magnitude, sigma_H0, centre_uT, semi_axes_uT,
// predicted_noise_uT, iterations, per_sample_magnitude, and the provenance block (schema_version, software_version,
// git_revision, input {file, sha256, columns}, created_utc).
[[nodiscard]] nlohmann::json calibration_json(const calib::CalibrationResult& r, const CalibrationInput& input);
// model "vector": Kc, bc, sigma_Kc, sigma_bc, K, b_uT, mounting_rotation, mounting_rotation_angle_deg,
// sigma_rotation_vector_deg, residual_rms_uT (of |h − B|), residual_rms_per_axis_uT, n_samples, n_used, outliers,
// provenance.
[[nodiscard]] nlohmann::json vector_calibration_json(const calib::VectorCalibration& v,
                                                     const CalibrationInput& input);
// model "vector" with temperature terms: Kc, bc, Kc_per_C, bc_per_C and their sigma_*, reference_temperature_C,
// temperature_spread_C, residual_rms_uT, n_samples, n_used, outliers, provenance.
[[nodiscard]] nlohmann::json temperature_calibration_json(const calib::TemperatureCalibration& t,
                                                          const CalibrationInput& input);

// model "vector" with on-board disturbances (--disturbance-columns): the vector keys, plus disturbance_columns
// (the channels in order), disturbances {CHANNEL: {coupling_uT_per_A, sigma, covariance, remanence_uT (or
// null), sigma_remanence_uT, linearity_chi2, linearity_dof, linearity_chi2_p, max_current_A, field_at_max_uT,
// zero_tolerance_A}}, calibration_given, noise_sigma_uT, noise_given, chi2_p, warnings.
[[nodiscard]] nlohmann::json disturbance_calibration_json(const calib::DisturbanceFit& f,
                                                          const CalibrationInput& input);

[[nodiscard]] std::string calibration_summary(const calib::CalibrationResult& r, const std::string& source);
[[nodiscard]] std::string vector_calibration_summary(const calib::VectorCalibration& v, const std::string& source);
[[nodiscard]] std::string temperature_calibration_summary(const calib::TemperatureCalibration& t,
                                                          const std::string& source);
[[nodiscard]] std::string disturbance_calibration_summary(const calib::DisturbanceFit& f, const std::string& source);

}  // namespace hh::cli
