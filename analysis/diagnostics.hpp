// SPDX-License-Identifier: MIT
#pragma once
// What the analysis estimates beyond the calibrations, and what it warns about because its model cannot
// describe it (docs/simulation.md, "What the harness does with it"): the MMC5983MA's temperature
// coefficients, the settle check, ambient steps between the ambient checks, and warnings about linearity,
// residual structure and the field difference between the two sensors. Value types only.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "store/vocabulary.hpp"

namespace hh::analysis {

// The smallest board-temperature spread (max − min over the campaign, °C) from which the temperature
// coefficients are estimated: below it the 0.78 °C step of the MMC5983MA's temperature channel leaves too few
// levels for a slope.
inline constexpr double kMinTempcoSpreadC = 2.0;

// Temperature coefficients of one sensor in its own (raw) axes: reading = (K·B + b)·(1 + α·ΔT) + β·ΔT.
struct TemperatureCoefficients {
  bool estimated = false;
  std::string reason;         // why not, when !estimated
  double spread_C = 0;        // max − min of the smoothed board temperature over the campaign's samples
  double reference_C = 0;     // T0 of ΔT = T − T0: the mean over the samples used
  int smoothing_degree = 0;   // polynomial in time through the per-set-point readings (dequantises them)
  std::size_t n_samples = 0;  // sphere-sweep samples in the scale fit
  double direction_r2 = 0;    // share of ΔT's variance over them that a function of the field direction explains
  Eigen::Vector3d scale_per_C = Eigen::Vector3d::Zero();  // α per axis, 1/°C
  Eigen::Vector3d scale_sigma_per_C = Eigen::Vector3d::Zero();
  // β per axis (µT/°C), from the ambient checks against the other sensor (std::nullopt without one): one
  // sensor alone cannot tell a drift of its offset from a drift of the lab field.
  std::optional<Eigen::Vector3d> offset_uT_per_C, offset_sigma_uT_per_C;
  std::string offset_reference;                                         // the sensor the offset is measured against
  std::size_t n_checks = 0;                                             // ambient checks in the offset fit
  Eigen::Vector3d reference_mean_reading_uT = Eigen::Vector3d::Zero();  // the reference's mean check reading
  // Simulation only: the truth of the same quantities (the offset against the same reference sensor, and the
  // chip's own β alone).
  std::optional<Eigen::Vector3d> truth_scale_per_C, truth_offset_uT_per_C, truth_chip_offset_uT_per_C;
};

// Per set point: the dwell's first third against its last third, per axis, against the noise.
struct SettleCheck {
  std::size_t n_checked = 0;                           // set points with at least 6 samples
  Eigen::Vector3d noise_uT = Eigen::Vector3d::Zero();  // pooled per-sample σ within the thirds
  double threshold_chi2 = 0;                           // per set point, 3 degrees of freedom
  double false_alarm = 0;                              // the campaign-wide false-alarm probability used
  std::vector<int> failed;                             // set points beyond the threshold
  double worst_difference_uT = 0;                      // largest |first − last third| among all
  std::optional<int> worst_setpoint;
  // Over the campaign: (first − last third) = −fraction · (commanded step into the set point), cage frame;
  // absent without a calibration or steps. The check fails when the fraction is beyond kSettleTransientSigma σ.
  std::optional<double> transient_fraction, transient_sigma;
  [[nodiscard]] bool transient_significant() const;
  // The campaign-level verdict: a settling transient that follows the commanded steps.
  [[nodiscard]] bool pass() const { return !transient_significant(); }
};

// A jump of the ambient field between two consecutive ambient checks beyond their noise and the drift.
struct DetectedAmbientStep {
  int check_before = 0, check_after = 0;              // set-point indices of the two checks
  double t_before_s = 0, t_after_s = 0;               // their mid times
  Eigen::Vector3d jump_uT = Eigen::Vector3d::Zero();  // difference minus the typical difference
  double sigma_multiple = 0;                          // largest |jump| / σ over the axes
};

struct AmbientSteps {
  std::size_t n_checks = 0;
  double threshold_sigma = 0;
  Eigen::Vector3d sigma_uT = Eigen::Vector3d::Zero();  // σ of a difference of consecutive checks, per axis
  std::vector<DetectedAmbientStep> steps;
  std::vector<int> affected_setpoints;  // set points between the two checks of a step (marked, not excluded)
};

// What the model cannot describe, as found in the data.
enum class WarningKind { settle, ambient_step, linearity, residual_structure, inhomogeneity, truth_fails };
[[nodiscard]] const char* to_string(WarningKind kind);

struct ModelWarning {
  WarningKind kind = WarningKind::settle;  // truth_fails: simulation, a check passes that the truth fails
  std::string message;
};

// The residuals of the verdict model per scenario step kind (dwell means against the commanded fields),
// against the noise of the dwell means.
struct ResidualStructure {
  store::StepKind step_kind = store::StepKind::sphere_sweep;
  std::size_t setpoints = 0;
  double chi2 = 0;
  double dof = 0;
  double p = 1;
  double rms_uT = 0;
};

struct SensorDiagnostics {
  TemperatureCoefficients temperature;
  SettleCheck settle;
  std::vector<ResidualStructure> residual_structure;
  std::vector<ModelWarning> warnings;
};

// The two sensors' calibrated fields at the same set points: a difference beyond their noise is a field that
// differs between their positions (or a calibration that does not hold).
struct SensorsDifference {
  std::string sensor_a, sensor_b;
  std::size_t setpoints = 0;
  Eigen::Vector3d mean_difference_uT = Eigen::Vector3d::Zero();  // h_a − h_b over the set points
  double rms_uT = 0;
  double chi2 = 0, dof = 0, p = 1;
};

struct RunDiagnostics {
  AmbientSteps ambient_steps;  // from every sensor's checks together, in the cage frame
  std::optional<SensorsDifference> sensors_difference;
  std::vector<ModelWarning> warnings;
};

}  // namespace hh::analysis
