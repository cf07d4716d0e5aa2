#pragma once
// Analysis of a run: per sensor, the calibrations (seed diagonal, full, known magnitude, vector) fitted on the
// sphere-sweep fit points, their scores on the hold-out points, coverage, drift, the two sensors compared,
// the orbit replay, verdicts against the scenario's thresholds, and — in simulation — every estimate's
// error against the simulator's truth. Everything is derived from the run store, so it can be redone.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "calib/types.hpp"
#include "calib/vector_fit.hpp"
#include "store/run_store.hpp"

namespace hh::reports {

// Error statistics of one quantity over the scored samples.
struct ErrorStats {
  std::size_t n = 0;
  double rms = 0, p95 = 0, max = 0, mean = 0;
};

struct ModelScores {
  ErrorStats magnitude_uT;  // |h| − |B_cmd|
  ErrorStats vector_uT;     // |R·h − B_cmd| (R = best alignment on the fit points; identity for vector)
  ErrorStats angle_deg;     // angle between R·h and B_cmd
};

// One calibration as the report shows it.
struct ModelCalibration {
  std::string name;  // diagonal, full, known_magnitude, vector
  bool ok = false;
  std::string refusal;  // why it could not be computed (when !ok)
  Eigen::Matrix3d Kc = Eigen::Matrix3d::Identity();
  Eigen::Vector3d bc = Eigen::Vector3d::Zero();
  double H0 = 0;
  double coverage = 0;
  Eigen::Matrix3d sigma_Kc = Eigen::Matrix3d::Zero();
  Eigen::Vector3d sigma_bc = Eigen::Vector3d::Zero();
  double residual_rms_uT = 0;  // the fit's own residual on the fit points
  Eigen::Vector3d predicted_sigma_offset_nT = Eigen::Vector3d::Zero();
  Eigen::Vector3d predicted_sigma_scale_ppm = Eigen::Vector3d::Zero();
  Eigen::Matrix3d alignment = Eigen::Matrix3d::Identity();  // R applied before vector scoring
  std::optional<calib::VectorCalibration> vector;           // the vector model's extra outputs
  ModelScores scores;                                       // on the hold-out points
  // Simulation only: errors against the truth. K_true, b_true are the sensor as the commanded fields see it:
  // the chip's K·B + b with B the true field the configured cage makes for a commanded one (the coil-matrix,
  // supply-gain and ambient errors of the simulated cage folded in), i.e. what a calibration against the
  // commanded fields can at best recover. The chip alone is in chip_*.
  std::optional<double> truth_scale_error_ppm;  // max |σᵢ(Kc·K_true) − 1| (known magnitude, vector) or spread
  std::optional<double> truth_offset_error_nT;  // |centre − b_true|
  std::optional<double> truth_rotation_error_deg;  // vector model: angle between R_est and R_true
  std::optional<double> chip_scale_error_ppm;
  std::optional<double> chip_offset_error_nT;
  // Every parameter against the ideal calibration Kc_true = K_true⁻¹, bc_true = −K_true⁻¹·b_true, the scalar
  // models after their alignment rotation (R·Kc, R·bc), which is how they are scored.
  std::optional<Eigen::Matrix3d> Kc_error;
  std::optional<Eigen::Vector3d> bc_error_uT;
};

struct Check {
  std::string name;   // e.g. vector_rms_uT
  std::string model;  // the calibration it judges
  double value = 0;
  double threshold = 0;
  bool lower_is_better = true;
  bool pass = false;
};

struct SensorAnalysis {
  std::string name;
  std::size_t n_samples = 0, n_flagged = 0, n_fit = 0, n_holdout = 0;
  std::vector<ModelCalibration> models;
  std::optional<double> sim_noise_uT;  // the simulated per-axis noise (truth)
  // Simulation only: how far the configured cage is from the simulated one, as the sensor sees it.
  std::optional<double> cage_scale_error_ppm;  // max |σᵢ(M) − 1|, M = C_true·diag(gain)·C_configured⁻¹
  std::optional<double> cage_offset_error_nT;  // |ambient_true − M·ambient_configured|
  // Simulation only: the sensor as the commanded fields see it (reading = K·B_commanded + b).
  std::optional<Eigen::Matrix3d> truth_K;
  std::optional<Eigen::Vector3d> truth_b_uT;
  // Drift seen by the ambient checks (coils off): calibrated (vector) field minus the first check.
  std::vector<std::pair<double, Eigen::Vector3d>> ambient_track;  // (t_s, field µT)
  std::optional<double> drift_max_uT;
  std::optional<double> drift_p;  // χ² p that the ambient checks agree within their noise
  // When p < 1e-3 the drift (a polynomial in time of this degree through the checks) was removed from every
  // sample before fitting and scoring; 0: no correction.
  int drift_correction_degree = 0;
  double drift_correction_max_uT = 0;
  std::optional<Eigen::Vector3d> drift_rate_uT_per_h;
  // Orbit replay: per set point, commanded and measured (vector-calibrated, dwell mean).
  std::vector<std::tuple<double, Eigen::Vector3d, Eigen::Vector3d>> orbit;  // (orbit t_s, commanded, measured)
  std::optional<ErrorStats> orbit_error_uT;
  // Residual per hold-out set point (vector model, dwell mean |error|), for the plot.
  std::vector<std::pair<int, double>> residual_per_setpoint;
  std::vector<double> magnitude_residuals_uT;  // hold-out |h| − |B| samples of the verdict model
  std::vector<Check> checks;
  std::string verdict;  // pass, fail, or "no thresholds"
  const ModelCalibration* model(const std::string& model_name) const;
};

struct RunAnalysis {
  std::map<std::string, std::string> meta;
  std::vector<store::SetpointRecord> setpoints;
  std::vector<store::EventRecord> events;
  std::vector<SensorAnalysis> sensors;
  std::optional<ErrorStats> sensors_compared_uT;  // |h_a − h_b| per hold-out set point (vector models)
  std::string verdict;                            // pass, fail, incomplete, no thresholds
  std::vector<std::string> warnings;
};

// Thresholds per sensor from run_meta "thresholds" (JSON: {"rm3100": {"model": "vector",
// "magnitude_rms_uT": 0.05, "vector_rms_uT": 0.1, "angle_rms_deg": 0.2, "coverage_min": 0.8,
// "drift_max_uT": 0.5}}).
[[nodiscard]] RunAnalysis analyse(const store::RunStore& store);

[[nodiscard]] ErrorStats error_stats(std::vector<double> values);

}  // namespace hh::reports
