// SPDX-License-Identifier: MIT
#pragma once
// Simulation only: the estimates against the simulator's truth. A calibration against commanded fields sees the
// chip through the configured cage, B_true = M·B_commanded + offset with M = C_true·diag(gain)·C_configured⁻¹
// and offset = ambient_true − M·ambient_configured, so it is compared with the chip seen through M as well as
// with the chip alone.
#include <optional>
#include <string>

#include <Eigen/Core>

#include "analysis/run_analysis.hpp"
#include "analysis/run_record.hpp"

namespace hh::analysis {

struct CageDeparture {
  Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
  Eigen::Vector3d offset_uT = Eigen::Vector3d::Zero();  // over the fit window (drift averaged in)
  double scale_error_ppm = 0;                           // max |σᵢ(M) − 1|
};

// std::nullopt without a cage truth that records the configured cage.
[[nodiscard]] std::optional<CageDeparture> cage_departure(const RunRecord& run);

// std::nullopt when the sensor was not simulated.
[[nodiscard]] std::optional<SensorTruthView> sensor_truth_view(const RunRecord& run, const std::string& sensor,
                                                               const std::optional<CageDeparture>& cage);

// Fills model.truth (an ok model only).
void compare_with_truth(ModelCalibration& model, const SensorTruthView& truth);

}  // namespace hh::analysis
