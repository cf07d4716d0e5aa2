// SPDX-License-Identifier: MIT
#pragma once
// The `joint` model of a run with scalar-reference readings: one fit of the cage and every sensor of the run
// (calib::fit_joint) on every set point but the hold-out ones, from the currents (read-back where they resolve
// finer), the reference's |B| and each sensor's dwell means. Per sensor it gives a calibration in the cage frame
// with its own budget (the fit's lines), an accuracy traceable to the reference, intrinsic parameters; for the
// run, the cage as measured (coil constants, angles, ambient, supply offsets). Its scores use the fit's own
// fields (the fitted cage) and readings with the fitted nonlinearity and temperature terms removed (joint_view).
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "analysis/run_analysis.hpp"
#include "analysis/sensor_samples.hpp"
#include "analysis/temperature_coefficients.hpp"
#include "analysis/uncertainty_budget.hpp"
#include "calib/joint_fit.hpp"

namespace hh::analysis {

struct JointRun {
  calib::JointResult fit;
  double mains_hz = 0;
  std::map<std::string, std::optional<BoardTemperature>> temperature;  // per sensor, as the fit used it
};

// std::nullopt without reference readings; with them, std::nullopt and the reason in `refusal` (and a warning)
// when the fit cannot be made (no cage configuration, a design that does not determine it).
[[nodiscard]] std::optional<JointRun> fit_joint_run(const RunRecord& run, const CageContext& cage,
                                                    std::vector<std::string>& warnings, std::string& refusal);

// The cage as the reports show it; the simulator's truth in simulation.
[[nodiscard]] JointCageAnalysis joint_cage_analysis(const JointRun& joint, const CageContext& cage,
                                                    const RunRecord& run);

// One sensor as its joint calibration scores it: its samples with the fitted nonlinearity and temperature
// terms removed (drift not corrected: the fit models the ambient's), and the fitted cage's field at every set
// point in place of the commanded one.
struct JointView {
  std::vector<store::SampleRecord> records;  // as recorded, the fitted terms removed
  SensorSamples samples;
  CageContext context;
};
[[nodiscard]] JointView joint_view(const JointRun& joint, const calib::JointSensorResult& sensor,
                                   const RunRecord& run, const CageContext& cage);

// The joint calibration of one sensor (kind joint): Kc, bc, budget, accuracy over the hold-out set points,
// symmetric gauge, the joint terms; std::nullopt when the fit has no such sensor.
[[nodiscard]] std::optional<ModelCalibration> joint_calibration(const JointRun& joint, const std::string& sensor,
                                                                const JointView& view, const RunRecord& run,
                                                                const CageContext& cage);

// A warning naming the noise component that dominates a channel's dwell means (per sensor axis, or the
// reference's |B|: one component), where it is not the white noise the weights would assume without the noise
// model: a constant per dwell (aliased pickup and ripple, settling) or a slow drift from set point to set point,
// with the figures and what may remove it. std::nullopt where the white noise dominates every axis.
// `mains_hz`: the run's mains_Hz (0: its samples were evenly spaced).
[[nodiscard]] std::optional<std::string> noise_warning(const std::string& channel,
                                                       std::span<const calib::NoiseComponents> axes, double mains_hz);

// The field the fitted cage makes at a set point (configured frame).
[[nodiscard]] Eigen::Vector3d joint_field_uT(const calib::JointCageResult& cage, const store::SetpointRecord& p,
                                             const Eigen::Vector3d& currents_A);

}  // namespace hh::analysis
