// SPDX-License-Identifier: MIT
#pragma once
// `harness characterize --reference scalar:SPEC`: the cage's coil constants and axis angles from a total-field
// magnetometer's |B|, fitted by the joint estimator of a campaign with a reference (calib/joint_fit.hpp) with no
// sensors, so the cage it writes is the one a campaign would fit. The configured cage is judged against the
// readings as cage/scalar_characterization.hpp does. The instrument is on a serial line in the lab, or simulated
// beside the simulated cage in-process, in virtual time.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "cage/cage_config.hpp"
#include "cage/cage_event.hpp"
#include "cage/scalar_characterization.hpp"
#include "cage/sim/cage_physics.hpp"

namespace hh::runner {

struct ScalarCharacterizeRequest {
  cage::CageConfig cage;
  std::string spec;  // after "scalar:": serial:DEVICE?... or sim?...
  std::optional<std::filesystem::path> sim_config;
  std::optional<std::string> sim_profile;  // a compiled-in profile's [cage] instead (excludes sim_config)
  std::optional<std::uint64_t> seed;
  int samples = 20;
  double current_fraction = 0.5;
};

struct ScalarCharacterizeResult {
  std::vector<cage::ScalarPoint> points;
  cage::ScalarCoilFit fit;            // the joint estimator's cage (joint_scalar_coil_fit)
  int drift_degree = 0;               // of the ambient's drift polynomial, chosen by its test
  cage::CageConsistency consistency;  // the configured cage against the reference's |B|
  std::string reference_name;
  std::optional<cage::sim::SimulatedCageTruth> truth;  // simulated cages: what the fit should recover
};

// The cage alone from its |B| points by calib::fit_joint (upper-triangular gauge, reported in the configured
// orientation; the ambient with a drift polynomial over the points' order, its degree chosen by the fit's Wald
// tests; weights from the noise model), in the terms of cage::ScalarCoilFit: geometry and its covariance, matrix
// and ambient (at the middle of the points) with their covariance, the orientation's σ excluded (it is the
// configured one's); chi2 of |B| against the readings' own σ. hh::InputError when the points cannot determine it.
[[nodiscard]] cage::ScalarCoilFit joint_scalar_coil_fit(const std::vector<cage::ScalarPoint>& points,
                                                        const cage::CageConfig& config, int* drift_degree = nullptr);

// Runs the scalar design and fits it. hh::InputError for a bad spec or simulation options; hh::HardwareError
// from the cage or the instrument; the stop signal propagates. The cage ends de-energised.
[[nodiscard]] ScalarCharacterizeResult characterize_cage_scalar(const ScalarCharacterizeRequest& request,
                                                                cage::EventSink sink,
                                                                const cage::ScalarProgress& progress);

}  // namespace hh::runner
