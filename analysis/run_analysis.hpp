// SPDX-License-Identifier: MIT
#pragma once
// What the analysis makes of a run: per sensor, the calibrations (the diagonal ellipsoid method of Hu et al.
// 2019, full, known magnitude, vector) fitted on the sphere-sweep fit points, their scores on the hold-out
// points, coverage, drift, the orbit replay, checks against the scenario's thresholds and a verdict; the two
// sensors compared; and — in simulation — every estimate's error against the simulator's truth. Value types
// only: the reports render them, nothing here reads the store.
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "analysis/diagnostics.hpp"
#include "analysis/error_stats.hpp"
#include "analysis/run_record.hpp"
#include "calib/joint_fit.hpp"
#include "calib/vector_fit.hpp"
#include "metrology/accuracy.hpp"
#include "metrology/axis_sweeps.hpp"
#include "metrology/budget.hpp"
#include "metrology/linearity.hpp"
#include "metrology/zero_field.hpp"
#include "store/vocabulary.hpp"
#include "vocabulary/check_name.hpp"

namespace hh::analysis {

struct ModelScores {
  ErrorStats magnitude_uT;  // |h| − |B_cmd|
  ErrorStats vector_uT;     // |R·h − B_cmd| (R = best alignment on the fit points; identity for vector)
  ErrorStats angle_deg;     // angle between R·h and B_cmd
};

// Simulation only: a calibration against the truth. K_true, b_true are the sensor as the commanded fields see
// it: the chip's K·B + b with B the true field the configured cage makes for a commanded one (the coil-matrix,
// supply-gain and ambient errors of the simulated cage folded in), i.e. what a calibration against the
// commanded fields can at best recover. The chip alone (against the true field) is in chip_*.
struct TruthErrors {
  double scale_error_ppm = 0;  // max |σᵢ(Kc·K_true) − 1| (absolute-scale models) or the spread of σᵢ
  double offset_error_nT = 0;  // |centre − b_true|
  std::optional<double> rotation_error_deg;  // vector model: angle between R_est and R_true
  double chip_scale_error_ppm = 0;
  double chip_offset_error_nT = 0;
  // Every parameter against the ideal calibration Kc_true = K_true⁻¹, bc_true = −K_true⁻¹·b_true, the scalar
  // models after their alignment rotation (R·Kc, R·bc), which is how they are scored.
  Eigen::Matrix3d Kc_error = Eigen::Matrix3d::Zero();
  Eigen::Vector3d bc_error_uT = Eigen::Vector3d::Zero();
};

// Simulation only: a model's calibrated hold-out readings (every sample) against the true field the chip saw
// (sensor_true_fields: at its position, over its own instants), and the share within the model's stated U95.
struct TrueScores {
  ErrorStats magnitude_uT, vector_uT, angle_deg;
  std::optional<double> within_U95;  // share of readings whose vector error is at most accuracy's vector_U95_uT
  std::size_t readings = 0;
};

// The joint model's own results for one sensor (calib/joint_fit.hpp): its intrinsic parameters (ppm, arcsec, nT,
// the definitions of calib::SensorIntrinsics), the terms its tests kept, its noise, and — in simulation — the
// chip's intrinsic parameters in the same terms at the temperature the estimate holds at.
struct JointSensorTerms {
  Eigen::Matrix<double, 9, 1> intrinsic = Eigen::Matrix<double, 9, 1>::Zero();
  Eigen::Matrix<double, 9, 1> intrinsic_sigma = Eigen::Matrix<double, 9, 1>::Zero();
  std::optional<Eigen::Matrix<double, 9, 1>> truth_intrinsic;
  bool quadratic = false, cubic = false, temperature = false;
  Eigen::Vector3d quadratic_per_uT = Eigen::Vector3d::Zero(), quadratic_sigma_per_uT = Eigen::Vector3d::Zero();
  Eigen::Vector3d cubic_per_uT2 = Eigen::Vector3d::Zero(), cubic_sigma_per_uT2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d sensitivity_tempco_per_C = Eigen::Vector3d::Zero();
  Eigen::Vector3d sensitivity_tempco_sigma_per_C = Eigen::Vector3d::Zero();
  Eigen::Vector3d offset_tempco_uT_per_C = Eigen::Vector3d::Zero(),
                  offset_tempco_sigma_uT_per_C = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> truth_sensitivity_tempco_per_C, truth_offset_tempco_uT_per_C;
  std::optional<double> parameters_at_C;  // absent: the campaign's own (no temperature channel)
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d rotation_sigma_deg = Eigen::Vector3d::Zero();
  std::array<calib::NoiseComponents, 3> noise;
  std::vector<std::string> selection;  // the tests on this sensor's terms
};

// One calibration of one sensor.
struct ModelCalibration {
  Model kind = Model::vector;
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
  // The uncertainty budget of the calibration as it is scored (R·Kc, R·bc) and the expanded uncertainty of a
  // calibrated reading over the hold-out set points; absent when the budget could not be propagated.
  std::optional<metrology::Budget> budget;
  std::optional<metrology::ReadingAccuracy> accuracy;
  // Scalar models: the calibration in its symmetric gauge (metrology/symmetric_gauge.hpp), free of the
  // alignment rotation, and its total σ there (from the budget's total covariance).
  std::optional<metrology::FitParams> symmetric;
  Eigen::Matrix3d sigma_total_Kc_symmetric = Eigen::Matrix3d::Zero();
  Eigen::Vector3d sigma_total_bc_symmetric = Eigen::Vector3d::Zero();
  std::optional<TruthErrors> truth;       // simulation only
  std::optional<TrueScores> scores_true;  // simulation only
  std::optional<JointSensorTerms> joint;  // the joint model only
};

// One threshold of the scenario against its value.
struct Check {
  CheckName name = CheckName::vector_rms_uT;
  Model model = Model::vector;  // the calibration it judges
  double value = 0;             // NaN when it could not be computed (a failed check)
  double threshold = 0;
  bool lower_is_better = true;
  bool pass = false;
  std::string detail;  // what a failure means, when the value alone does not say (cage_consistency)
};

// Samples excluded for their flags, by kind (a sample may carry several).
struct FlaggedCounts {
  std::size_t total = 0, saturated = 0, stale = 0, frozen = 0;
};

// The drift seen at the ambient checks (coils off).
struct DriftAnalysis {
  // Calibrated (vector) field at each check, by its start time.
  std::vector<std::pair<double, Eigen::Vector3d>> ambient_track;  // (t_s, field µT)
  std::optional<double> max_uT;                                   // largest |check − first check|
  std::optional<Eigen::Vector3d> rate_uT_per_h;                   // least-squares slope per axis
  std::optional<double> checks_agree_p;                           // χ² p that the checks agree within their noise
  // When p < 1e-3 the drift (a polynomial in time of this degree through the checks) was removed from every
  // sample before fitting and scoring; 0: no correction.
  int correction_degree = 0;
  double correction_max_uT = 0;
};

// Simulation only: the simulated cage and sensor against what the harness was told.
struct SensorTruthView {
  std::optional<double> noise_uT;  // the simulated per-sample noise per axis
  // The sensor as the commanded fields see it (reading = K·B_commanded + b) and its ideal calibration.
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Eigen::Vector3d b_uT = Eigen::Vector3d::Zero();
  // The chip alone against the true field.
  Eigen::Matrix3d chip_K = Eigen::Matrix3d::Identity();
  Eigen::Vector3d chip_b_uT = Eigen::Vector3d::Zero();
  // How far the configured cage is from the simulated one, as the sensor sees it; absent without a cage truth.
  std::optional<double> cage_scale_error_ppm;  // max |σᵢ(M) − 1|, M = C_true·diag(gain)·C_configured⁻¹
  std::optional<double> cage_offset_error_nT;  // |ambient_true − M·ambient_configured|
};

struct OrbitPoint {
  double t_s = 0;  // orbit time
  Eigen::Vector3d commanded_uT = Eigen::Vector3d::Zero();
  Eigen::Vector3d measured_uT = Eigen::Vector3d::Zero();  // vector-calibrated dwell mean
};

struct SensorAnalysis {
  std::string name;
  std::size_t n_samples = 0, n_fit = 0, n_holdout = 0;
  FlaggedCounts flagged;
  std::vector<ModelCalibration> models;
  std::optional<SensorTruthView> truth;
  DriftAnalysis drift;
  std::vector<OrbitPoint> orbit;
  std::optional<ErrorStats> orbit_error_uT;
  // Residual per hold-out set point (vector model, dwell mean |error|), for the plot.
  std::vector<std::pair<int, double>> residual_per_setpoint;
  std::vector<double> magnitude_residuals_uT;  // hold-out |h| − |B| samples of the verdict model
  // Scores of the verdict model beyond the sphere sweep: linearity from the magnitude steps, the zero-field
  // offset from the null steps, per-axis scale and orthogonality from the axis sweeps; absent without them.
  Model scores_model = Model::vector;
  std::optional<metrology::Linearity> linearity;
  std::optional<metrology::ZeroField> zero_field;
  std::optional<metrology::AxisSweepScores> axis_sweeps;
  // The verdict model's calibrated |h| (dwell means) against the scalar reference's |B| per hold-out set point
  // (all measured set points but the ambient checks when there is no hold-out); absent without a reference.
  std::optional<ErrorStats> reference_magnitude_uT;
  std::vector<Check> checks;
  std::vector<Check> truth_checks;           // simulation: the truth's ideal calibration through the same thresholds
  Verdict verdict = Verdict::no_thresholds;  // pass, fail or no_thresholds
  std::string verdict_basis;                 // what the accuracy claim rests on
  // The model whose accuracy is the sensor's claim: the joint model where the run has one, else the verdict model.
  Model claim_model = Model::vector;
  SensorDiagnostics diagnostics;  // settle, ambient steps, temperature, model warnings
  [[nodiscard]] const ModelCalibration* model(Model kind) const;
};

// The configured cage against a scalar reference's |B| over the campaign's set points
// (cage::check_cage_consistency), as the reports show it.
struct CageConsistencyResult {
  Eigen::Vector3d coil_constant_error_ppm = Eigen::Vector3d::Zero();     // reference-implied minus configured
  Eigen::Vector3d coil_constant_sigma_ppm = Eigen::Vector3d::Zero();     // combined σ (fit and stated cage)
  Eigen::Vector3d orthogonality_error_arcsec = Eigen::Vector3d::Zero();  // pairs (x, y), (x, z), (y, z)
  Eigen::Vector3d orthogonality_sigma_arcsec = Eigen::Vector3d::Zero();
  double chi2 = 0;
  int dof = 6;
  double chi2_p = 1;
  double alpha = 0.01;  // consistent when chi2_p >= alpha
  bool consistent = false;
  bool uncertainty_stated = false;
  std::string basis;
  int setpoints = 0;               // in the fit
  double fit_residual_rms_nT = 0;  // of |B| about the fitted coil model
  double fit_chi2_per_dof = 0;     // > 1: the readings scatter beyond their σ (drift, pickup); σ widened by it
  // How the cage was measured: the joint fit's cage against the configured one, the fit's σ and the statement
  // combined; or the linear |B|² fit of the set points alone (no joint fit). results.json `method`.
  enum class Method { scalar, joint };
  Method method = Method::scalar;
  // The coil constants and angles measured, with the measurement's own σ; each finding names an axis or pair the
  // configuration misstates beyond what the reference resolves.
  Eigen::Vector3d measured_coil_constant_uT_per_A = Eigen::Vector3d::Zero();
  Eigen::Vector3d measured_coil_constant_sigma_uT_per_A = Eigen::Vector3d::Zero();
  Eigen::Vector3d measured_orthogonality_arcsec = Eigen::Vector3d::Zero();
  Eigen::Vector3d measured_orthogonality_sigma_arcsec = Eigen::Vector3d::Zero();
  std::vector<std::string> findings;
};

// The cage as the joint fit measured it (calib/joint_fit.hpp): coil constants and axis angles against the
// configured ones with the fit's own σ, the ambient, each supply's offset per polarity; in simulation the
// simulator's true cage in the same terms.
struct JointCageTruth {
  Eigen::Vector3d coil_constant_uT_per_A = Eigen::Vector3d::Zero();
  Eigen::Vector3d coil_constant_error_ppm = Eigen::Vector3d::Zero();  // true minus configured
  Eigen::Vector3d orthogonality_arcsec = Eigen::Vector3d::Zero();     // angle − 90°, pairs (x,y), (x,z), (y,z)
  Eigen::Vector3d orthogonality_error_arcsec = Eigen::Vector3d::Zero();
  std::array<std::array<double, 2>, 3> supply_offset_A{};  // [axis][positive, negative]
};
struct JointCageAnalysis {
  Eigen::Matrix3d coil_matrix_uT_per_A = Eigen::Matrix3d::Identity();  // configured orientation
  Eigen::Vector3d coil_constant_uT_per_A = Eigen::Vector3d::Zero(),
                  coil_constant_sigma_uT_per_A = Eigen::Vector3d::Zero();
  Eigen::Vector3d coil_constant_error_ppm = Eigen::Vector3d::Zero(),
                  coil_constant_sigma_ppm = Eigen::Vector3d::Zero();
  Eigen::Vector3d orthogonality_arcsec = Eigen::Vector3d::Zero(),
                  orthogonality_error_arcsec = Eigen::Vector3d::Zero();
  Eigen::Vector3d orthogonality_sigma_arcsec = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 6, 6> shape_covariance = Eigen::Matrix<double, 6, 6>::Zero();  // ppm, arcsec
  Eigen::Vector3d ambient_uT = Eigen::Vector3d::Zero(), ambient_sigma_uT = Eigen::Vector3d::Zero();
  std::array<std::array<double, 2>, 3> supply_offset_A{}, supply_offset_sigma_A{};
  std::array<std::array<bool, 2>, 3> supply_offset_fitted{};
  double chi2_per_dof = 0;  // the reference's residuals against its own readings' σ
  // The residual ambient common to every instrument (σ per component, µT; correlation per set point); 0: none shown.
  double common_drift_uT = 0, common_drift_correlation = 0, common_per_dwell_uT = 0;
  int drift_degree = 0;
  double orientation_sigma_arcsec = 0;
  calib::NoiseComponents reference_noise;
  std::vector<std::string> selection;
  int setpoints = 0, observations = 0, parameters = 0;
  std::optional<JointCageTruth> truth;  // simulation only
};

// The scalar reference of the campaign.
struct ReferenceAnalysis {
  std::string instrument;  // run_meta reference_name
  std::string connection;  // as used (the simulated spec in simulation)
  std::string cage_name;   // the cage judged
  std::size_t setpoints = 0;
  double stated_sigma_uT = 0;  // of one reading
  double scale_sigma = 0;      // the reference's own calibration, relative
  // |B_commanded| − |B_reference| per set point (the configured cage's magnitudes against the reference).
  ErrorStats commanded_minus_reference_uT;
  std::optional<CageConsistencyResult> consistency;
  std::string consistency_refusal;         // why the check could not be made (too few set points, ...)
  std::optional<JointCageAnalysis> joint;  // the joint fit's cage
  std::string joint_refusal;               // why there is none
};

struct RunAnalysis {
  RunRecord record;  // what was analysed, for provenance, events, plots and export
  std::vector<SensorAnalysis> sensors;
  std::optional<ErrorStats> sensors_compared_uT;  // |h_a − h_b| per hold-out set point (vector models)
  Verdict verdict = Verdict::no_thresholds;       // pass, fail, incomplete, no_thresholds
  // How the budgets were propagated, and which current each axis's commanded field was computed from.
  std::string propagation;
  std::string current_choice;
  std::optional<std::string> cage_uncertainty_source;  // the stated cage uncertainty's basis, when stated
  std::optional<ReferenceAnalysis> reference;          // runs with a scalar reference
  std::vector<std::string> warnings;
  RunDiagnostics diagnostics;  // the two sensors compared beyond their noise
};

}  // namespace hh::analysis
