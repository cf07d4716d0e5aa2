// SPDX-License-Identifier: MIT
#pragma once
// The calibration JSON, written in one place: `harness calibrate --json` (and the Python module's calibrate,
// which returns the same document) and `harness calibration export --format json`. Its keys are the constants of
// calibration_key, which the reader (calibration_file.hpp) and the C header's provenance use too.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calib/disturbance_fit.hpp"
#include "calib/temperature_vector_fit.hpp"
#include "calib/types.hpp"
#include "calib/vector_fit.hpp"
#include "calib_io/calibration_file.hpp"

namespace hh::calib_io {

// The keys a reader of the calibration JSON relies on (docs/commands.md, "harness calibrate"; docs/calibrate.md).
namespace calibration_key {
inline constexpr const char* model = "model";
inline constexpr const char* Kc = "Kc";
inline constexpr const char* bc = "bc";
inline constexpr const char* sigma_Kc = "sigma_Kc";
inline constexpr const char* sigma_bc = "sigma_bc";
inline constexpr const char* reference_temperature_C = "reference_temperature_C";
inline constexpr const char* Kc_per_C = "Kc_per_C";
inline constexpr const char* bc_per_C = "bc_per_C";
inline constexpr const char* sigma_Kc_per_C = "sigma_Kc_per_C";
inline constexpr const char* sigma_bc_per_C = "sigma_bc_per_C";
// The export's temperature block ({reference_C, Kc_per_C, bc_per_C, sigma_*}) and its provenance block.
inline constexpr const char* temperature = "temperature";
inline constexpr const char* reference_C = "reference_C";
inline constexpr const char* provenance = "provenance";
// Provenance, at the top level of calibrate's JSON and inside the export's provenance block.
inline constexpr const char* software_version = "software_version";
inline constexpr const char* git_revision = "git_revision";
inline constexpr const char* created_utc = "created_utc";
inline constexpr const char* input = "input";
inline constexpr const char* input_file = "file";
inline constexpr const char* input_sha256 = "sha256";
// Read from a campaign's results.json run block into the provenance.
inline constexpr const char* run_started_utc = "run_started_utc";
// On-board disturbances (--disturbance-columns): the channels in order, and per channel its terms.
inline constexpr const char* disturbance_columns = "disturbance_columns";
inline constexpr const char* disturbances = "disturbances";
inline constexpr const char* coupling_uT_per_A = "coupling_uT_per_A";
inline constexpr const char* sigma = "sigma";  // of the coupling, µT/A
inline constexpr const char* covariance = "covariance";
inline constexpr const char* remanence_uT = "remanence_uT";  // null when not fitted
inline constexpr const char* sigma_remanence_uT = "sigma_remanence_uT";
inline constexpr const char* linearity_chi2 = "linearity_chi2";
inline constexpr const char* linearity_dof = "linearity_dof";
inline constexpr const char* linearity_chi2_p = "linearity_chi2_p";
inline constexpr const char* max_current_A = "max_current_A";
inline constexpr const char* field_at_max_uT = "field_at_max_uT";
inline constexpr const char* zero_tolerance_A = "zero_tolerance_A";
inline constexpr const char* calibration_given = "calibration_given";
inline constexpr const char* noise_sigma_uT = "noise_sigma_uT";
inline constexpr const char* noise_given = "noise_given";
// A campaign's results.json holds one calibration per sensor and model at sensors.NAME.calibration.MODEL, with
// the keys above; a model the campaign could not fit holds only `refused` (why).
inline constexpr const char* results_sensors = "sensors";
inline constexpr const char* results_calibration = "calibration";
inline constexpr const char* refused = "refused";
}  // namespace calibration_key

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

// The documented JSON of a calibration read back (schema "helmholtz-harness-calibration", schema_version):
// `harness calibration export --format json`.
[[nodiscard]] nlohmann::json export_json(const LoadedCalibration& c, const std::string& exported_utc);

inline constexpr int kExportSchemaVersion = 1;

}  // namespace hh::calib_io
