// SPDX-License-Identifier: MIT
#pragma once
// `harness characterize`: drive the cage's characterisation design, read a reference in the cage frame, fit
// the coil model. The reference is the simulator's ideal one (the simulated cage in-process, in virtual time),
// or a magnetometer on the same rig as a campaign's, real or simulated, read through a calibration made
// independently of this cage.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "cage/cage_config.hpp"
#include "cage/cage_event.hpp"
#include "cage/characterization.hpp"
#include "cage/sim/cage_physics.hpp"
#include "runner/rig_spec.hpp"
#include "vocabulary/sensor_kind.hpp"

namespace hh::runner {

struct CharacterizeRequest {
  cage::CageConfig cage;
  // The reference: a magnetometer on the rig, read through its calibration in the cage frame; none: the simulator's
  // ideal reference (--reference sim).
  std::optional<SensorKind> sensor;
  // The magnetometer's calibration: FILE (load_reference_calibration); none: the simulator's truth (--sim).
  std::optional<std::filesystem::path> sensor_calibration;
  bool sim = false;  // a magnetometer: the simulated cage and chips instead of the lab's
  BusSpec bus;       // a magnetometer in the lab: its bus
  std::optional<std::filesystem::path> sim_config;
  std::optional<std::string> sim_profile;  // a compiled-in profile (ideal, realistic, harsh) instead of sim_config
  std::optional<std::uint64_t> seed;       // overrides the simulation config's
  cage::CharacterizationOptions options;
};

struct CharacterizeResult {
  std::vector<cage::CharacterizationPoint> points;
  cage::CoilModelFit fit;
  std::string reference_name;
  std::optional<cage::sim::SimTruth> truth;  // simulated cages: what the fit should recover
  double end_time_s = 0;                     // Clock time at the end (the truth's ambient drifts)
};

// Runs the design and fits it. hh::InputError for a bad calibration or simulation config, or "truth" in the
// lab; hh::HardwareError from the rig; the stop signal propagates. The cage ends de-energised.
[[nodiscard]] CharacterizeResult characterize_cage(const CharacterizeRequest& request, cage::EventSink sink,
                                                   const cage::CharacterizationProgress& progress);

// The fit against the simulator's truth: the largest error of the matrix against the true matrix as seen
// through each supply's gain error, and of the ambient against the true ambient at `t_s`.
struct FitErrors {
  double matrix_uT_per_A = 0;
  double ambient_uT = 0;
};
[[nodiscard]] FitErrors fit_errors(const cage::CoilModelFit& fit, const cage::sim::SimTruth& truth, double t_s);

}  // namespace hh::runner
