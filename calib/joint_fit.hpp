// SPDX-License-Identifier: MIT
#pragma once
// The joint calibration of a cage and its sensors against a scalar (total-field) reference: one weighted
// nonlinear least-squares fit (Levenberg–Marquardt on analytic derivatives) of
//   B_p       = C·Ĩ_p + A(t_p),    Ĩ_p,k = I_p,k + o_k^(sign I_p,k)   (an axis at zero carries no offset)
//   m_p       = |B_p|                                                   (the reference's dwell-mean |B|)
//   y_s,p     = g_s(K_s·B_p + b_s)·(1 + α_s·ΔT) + β_s·ΔT,  g(x) = x + k2·x² + k3·x³ per axis
// with A(t) = Σ_d a_d·P_d(τ) (Legendre polynomials in the campaign's normalised time, degree chosen by the data),
// the nonlinearity and temperature terms where the data demand them (Wald χ² tests on nested models, robust to
// correlated residuals), and weights from a noise model estimated from the residuals (calib/noise_model.hpp).
//
// |B| cannot see a rotation of the whole field, and the sensors absorb one (C → QC, A → QA, K → K·Qᵀ leaves every
// observation unchanged). The fit fixes it as Merayo et al. (Meas. Sci. Technol. 11 (2000) 120) fix a sensor's:
// C upper triangular with a positive diagonal — the x coil's axis defines X, the y coil's axis lies in the XY
// plane. Results are then reported in the configured orientation (the rotation that brings the fitted C closest
// to the configured one, orthogonal Procrustes), which rests on the cage's stated orientation: its σ comes from
// the stated coil-matrix covariance's rotational part (line `cage_coil_matrix`) and enters no gauge-invariant
// quantity (coil constants and angles, every sensor's intrinsic parameters).
//
// docs/uncertainty-budget.md ("The joint model") states the model, the tests, the noise model and the lines.
#include <array>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "calib/noise_model.hpp"

namespace hh::calib {

// One set point of the campaign.
struct JointSetpoint {
  double t_s = 0;                                        // the dwell's middle (s)
  Eigen::Vector3d currents_A = Eigen::Vector3d::Zero();  // signed set (or read-back) currents
  std::optional<double> reference_uT;                    // the scalar reference's dwell-mean |B|
  double reference_sigma_uT = 0;                         // its σ from its readings (> 0 where read)
};

// One sensor's dwell at one set point.
struct SensorDwell {
  Eigen::Vector3d mean_uT = Eigen::Vector3d::Zero();  // the dwell-mean reading, sensor axes
  int samples = 0;
  // The within-dwell scatter (dwell_scatter): sum of squares per axis and its degrees of freedom.
  Eigen::Vector3d scatter_ss_uT2 = Eigen::Vector3d::Zero();
  int scatter_dof = 0;
  double temperature_C = std::numeric_limits<double>::quiet_NaN();  // board temperature; NaN: not measured
};

struct JointSensor {
  std::string name;
  std::vector<std::optional<SensorDwell>> dwells;  // one per set point; nullopt: not read there (or held out)
};

// Whether a group of terms is fitted: chosen by its test, always, or never.
enum class TermChoice { automatic, fitted, omitted };

struct JointOptions {
  Eigen::Matrix3d configured_coil_matrix_uT_per_A = Eigen::Matrix3d::Identity();  // start and orientation
  Eigen::Vector3d configured_ambient_uT = Eigen::Vector3d::Zero();                // start
  // The stated coil-matrix covariance (vec row-major, (µT/A)²): the orientation's σ.
  Eigen::Matrix<double, 9, 9> coil_matrix_covariance = Eigen::Matrix<double, 9, 9>::Zero();
  std::optional<int> drift_degree;  // fixed; otherwise chosen from 0 … max_drift_degree
  int max_drift_degree = 8;
  bool supply_offsets = true;  // each supply's offset per polarity, where the design determines it
  TermChoice quadratic = TermChoice::automatic;
  TermChoice cubic = TermChoice::automatic;
  TermChoice temperature = TermChoice::automatic;  // sensors whose dwells carry a temperature
  double selection_alpha = 0.01;                   // a group is kept when its test has p below this
  int hac_lags = 20;                               // neighbouring set points whose residuals may correlate
  double reference_temperature_C = 25;             // ΔT = T − this (the chip's datasheet reference)
  double reference_scale_sigma = 0;                // the reference's own relative calibration σ (line `reference`)
  double mains_hz = 0;                             // informative only (the scatter is computed by the caller)
  // The sensors' 1/f noise (line `flicker`): its level is measured from the residuals and carried down to
  // 1/flicker_horizon_s, so the offsets and trends are stated as the chip's mean over that long about the
  // campaign (a 1/f spectrum has no mean over an unbounded time). 0: no flicker line.
  double flicker_horizon_s = 86400;
  // The residual ambient common to every instrument at one instant (noise_model.hpp, common_drift_level): in the
  // weights and the budget (line `common_drift`) where the data show it. false: each channel on its own.
  bool common_drift = true;
  int max_iterations = 60;
};

// The budget lines of the joint fit, in order; "total" is their sum.
inline constexpr std::array<const char*, 9> kJointLines = {"noise",     "per_dwell",    "drift",
                                                           "reference", "nonlinearity", "temperature",
                                                           "flicker",   "common_drift", "cage_coil_matrix"};
inline constexpr int kJointLineCount = static_cast<int>(kJointLines.size());

// A covariance per line (kJointLines order) and their sum.
template <int N>
struct LinedCovariance {
  std::array<Eigen::Matrix<double, N, N>, kJointLines.size()> lines{};
  Eigen::Matrix<double, N, N> total = Eigen::Matrix<double, N, N>::Zero();
};

// A sensor's intrinsic parameters, defined from the rows of K (its sensing axes in the cage frame), so that
// they do not depend on the frame: scale errors |row i| − 1, the angles between sensing axes less 90° for the
// pairs (x, y), (x, z), (y, z) (positive: wider than a right angle), and the offsets b. For the simulator's chip,
// K = S·R and b = h (sensors/sim), the same definitions give its truth.
struct SensorIntrinsics {
  Eigen::Vector3d scale_error_ppm = Eigen::Vector3d::Zero();
  Eigen::Vector3d nonorthogonality_arcsec = Eigen::Vector3d::Zero();
  Eigen::Vector3d offset_nT = Eigen::Vector3d::Zero();
};
[[nodiscard]] SensorIntrinsics sensor_intrinsics(const Eigen::Matrix3d& K, const Eigen::Vector3d& b_uT);
// As one vector: scale (ppm), angles (arcsec), offsets (nT).
[[nodiscard]] Eigen::Matrix<double, 9, 1> intrinsic_vector(const SensorIntrinsics& i);

// A cage's coil geometry in the same terms: coil constants |C(:, j)| and the angles between the coil axes less
// 90°, pairs (x, y), (x, z), (y, z).
struct CoilShape {
  Eigen::Vector3d coil_constant_uT_per_A = Eigen::Vector3d::Zero();
  Eigen::Vector3d orthogonality_arcsec = Eigen::Vector3d::Zero();
};
[[nodiscard]] CoilShape coil_shape(const Eigen::Matrix3d& coil_matrix_uT_per_A);

struct JointSensorResult {
  std::string name;
  // The linear part in the cage frame (configured orientation): y ≈ K·B + b, h = Kc·y + bc.
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity(), Kc = Eigen::Matrix3d::Identity();
  Eigen::Vector3d b_uT = Eigen::Vector3d::Zero(), bc_uT = Eigen::Vector3d::Zero();
  LinedCovariance<12> calibration;  // of (Kc row-major, bc µT), cage frame
  SensorIntrinsics intrinsics;
  LinedCovariance<9> intrinsic;  // of intrinsic_vector (ppm, arcsec, nT); no cage_coil_matrix share
  // K = R·S (polar): the sensor's rotation to the cage frame, and the 1σ of its small rotation vector (deg,
  // cage frame), which rests on the cage's stated orientation.
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d rotation_sigma_deg = Eigen::Vector3d::Zero();
  // Nonlinearity and temperature terms (zero where not fitted) with 1σ, and each group's test.
  bool quadratic_fitted = false, cubic_fitted = false, temperature_fitted = false;
  Eigen::Vector3d quadratic_per_uT = Eigen::Vector3d::Zero(), quadratic_sigma_per_uT = Eigen::Vector3d::Zero();
  Eigen::Vector3d cubic_per_uT2 = Eigen::Vector3d::Zero(), cubic_sigma_per_uT2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d sensitivity_tempco_per_C = Eigen::Vector3d::Zero(),
                  sensitivity_tempco_sigma_per_C = Eigen::Vector3d::Zero();
  Eigen::Vector3d offset_tempco_uT_per_C = Eigen::Vector3d::Zero(),
                  offset_tempco_sigma_uT_per_C = Eigen::Vector3d::Zero();
  std::optional<double> quadratic_p, cubic_p, temperature_p;  // the tests' p (absent: not tested)
  bool has_temperature = false;
  // Where K and b hold: the reference temperature when the temperature terms were fitted, else the dwells' mean
  // board temperature (measured), else absent (not measured: the campaign's own, unknown).
  std::optional<double> parameters_at_C;
  std::array<NoiseComponents, 3> noise;  // per sensor axis
  int dwells = 0;
};

struct JointCageResult {
  Eigen::Matrix3d coil_matrix_uT_per_A = Eigen::Matrix3d::Identity();        // configured orientation
  Eigen::Matrix3d coil_matrix_gauge_uT_per_A = Eigen::Matrix3d::Identity();  // upper triangular
  Eigen::Matrix3d orientation = Eigen::Matrix3d::Identity();                 // gauge → configured frame
  double orientation_sigma_arcsec = 0;                                       // RMS rotation, from the statement
  CoilShape shape;
  LinedCovariance<6> shape_covariance;                   // coil constants (µT/A), angles (arcsec)
  Eigen::Vector3d ambient_uT = Eigen::Vector3d::Zero();  // A at the campaign's middle, configured frame
  Eigen::Vector3d ambient_sigma_uT = Eigen::Vector3d::Zero();
  int drift_degree = 0;
  double t_first_s = 0, t_last_s = 0;      // the time span the drift polynomial is defined over
  Eigen::Matrix3Xd drift_coefficients_uT;  // configured frame, one Legendre degree per column (column 0 = a0)
  // Each supply's offset per polarity (A), 0 where not fitted; [axis][0: positive, 1: negative].
  std::array<std::array<bool, 2>, 3> offset_fitted{};
  std::array<std::array<double, 2>, 3> offset_A{}, offset_sigma_A{};
  // (vec C row-major, ambient) in the configured frame and its covariance, orientation included: a cage file's
  // statement (harness characterize).
  Eigen::Matrix<double, 12, 12> model_covariance = Eigen::Matrix<double, 12, 12>::Zero();
  NoiseComponents reference_noise;
  // The residual ambient common to every instrument (σ per component, µT, and its correlation from one set point to
  // the next); 0 where the data show none.
  double common_drift_uT = 0, common_drift_correlation = 0;
  double common_per_dwell_uT = 0;     // its part independent from set point to set point (σ per component, µT)
  double reference_chi2_per_dof = 0;  // the reference's residuals against its readings' own σ
  int reference_points = 0;
  [[nodiscard]] Eigen::Vector3d ambient_at(double t_s) const;  // configured frame
};

struct JointResult {
  JointCageResult cage;
  std::vector<JointSensorResult> sensors;
  int observations = 0, parameters = 0, setpoints = 0, iterations = 0;
  double chi2 = 0;  // with the noise model's weights
  double dof = 0;
  std::vector<std::string> selection;  // one sentence per test made, in order
};

// Throws CalibrationRefused when the data cannot determine the model: no reference readings, too few of them,
// a sensor with too few dwells, sizes that disagree, non-finite values, or a design that leaves a parameter
// undetermined (named in the message).
[[nodiscard]] JointResult fit_joint(const std::vector<JointSetpoint>& setpoints,
                                    const std::vector<JointSensor>& sensors, const JointOptions& options);

// ---- Prediction: the Cramér–Rao covariance of a design, without data -------------------------------------------

struct DesignSensor {
  std::string name;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  // the expected sensor (cage frame)
  Eigen::Vector3d b_uT = Eigen::Vector3d::Zero();
  Eigen::Vector3d noise_per_sample_uT = Eigen::Vector3d::Constant(0.015);  // white, per axis
  double per_dwell_uT = 0;                                                 // σ of a constant per dwell
  int samples_per_dwell = 10;
  std::vector<bool> reads;  // per set point (empty: every set point)
  // Board temperature per set point where the sensor has a channel (empty: none); the temperature terms are then
  // part of the design.
  std::vector<double> temperature_C;
  bool quadratic = true, cubic = true;
};

struct JointPrediction {
  CoilShape shape_sigma;  // 1σ: coil constants (µT/A), angles (arcsec)
  Eigen::Vector3d coil_constant_sigma_ppm = Eigen::Vector3d::Zero();
  Eigen::Vector3d ambient_sigma_uT = Eigen::Vector3d::Zero();
  std::vector<SensorIntrinsics> sensor_sigma;              // per sensor, 1σ of its intrinsic parameters
  std::vector<Eigen::Matrix<double, 12, 12>> calibration;  // per sensor, (Kc, bc) without the orientation
  int parameters = 0;
};

// The set points' reference_uT says which have a reading (its value is ignored; reference_sigma_uT is its σ).
// Throws CalibrationRefused for a design that does not determine the model (named as fit_joint does).
[[nodiscard]] JointPrediction predict_joint(const std::vector<JointSetpoint>& design,
                                            const std::vector<DesignSensor>& sensors, const JointOptions& options,
                                            int drift_degree = 0);

}  // namespace hh::calib
