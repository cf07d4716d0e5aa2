// SPDX-License-Identifier: MIT
#pragma once
// The four calibrations of one sensor, fitted on its sphere-sweep fit points, with their coverage factors.
#include <string>
#include <vector>

#include "analysis/run_analysis.hpp"
#include "analysis/sensor_samples.hpp"

namespace hh::analysis {

// diagonal, full and known_magnitude (each fit sample held to its own commanded |B|) and vector, in that order; a
// model the data cannot support is returned refused. No fit points: no models, and a warning. Warnings name the
// sensor.
[[nodiscard]] std::vector<ModelCalibration> fit_models(const SensorSamples& samples, const std::string& sensor,
                                                       std::vector<std::string>& warnings);

// h = R·(Kc·raw + bc), R the model's alignment: the calibrated readings in the cage frame.
[[nodiscard]] calib::Samples apply(const ModelCalibration& model, const calib::Samples& raw);

}  // namespace hh::analysis
