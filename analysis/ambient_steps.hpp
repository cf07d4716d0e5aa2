// SPDX-License-Identifier: MIT
#pragma once
// Steps of the ambient field (a car, a lift) found at the ambient checks: consecutive checks differ by more
// than their noise and the run's drift allow. Each sensor's check means are calibrated into the cage frame and
// averaged over the sensors (a step of the lab field is the same for both; each chip's own noise and its
// aliasing of the mains are not). Each check is its last third: the coils were just switched off, and a
// settling tail stays out of it. The drift's steady part is the median difference per unit time; the scatter
// of the differences about it (a robust σ from their median absolute deviation, never below the checks' own
// noise) is what the random walk and the noise allow. The set points between the two checks of a step are
// marked, not excluded: the drift correction cannot follow a step, so their offsets may be off by up to it.
#include <string>
#include <utility>
#include <vector>

#include "analysis/diagnostics.hpp"
#include "analysis/run_analysis.hpp"

namespace hh::analysis {

// A difference beyond this many σ on any axis is a step.
inline constexpr double kAmbientStepSigma = 5.0;

// One sensor's samples and the calibration that maps them to the cage frame.
struct CalibratedSensor {
  const std::vector<store::SampleRecord>* samples = nullptr;
  const ModelCalibration* model = nullptr;
};

[[nodiscard]] AmbientSteps ambient_steps(const std::vector<CalibratedSensor>& sensors, const RunRecord& run);

}  // namespace hh::analysis
