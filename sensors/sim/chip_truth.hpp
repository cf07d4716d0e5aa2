// SPDX-License-Identifier: MIT
#pragma once
// What the simulator really did to a chip, recorded apart from the measurements so the harness itself can be
// scored: the driver's µT reading follows reading = K·B_cage + b_uT plus noise and quantisation. The run's
// record of it is store::SensorTruth (runner/rig.cpp writes one from the other).
#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "sensors/sample.hpp"

namespace hh::sensors::sim {

struct ChipTruth {
  SensorKind sensor = SensorKind::rm3100;
  std::uint8_t address = 0;
  std::uint64_t seed = 0;
  Eigen::Matrix3d sensor_from_cage = Eigen::Matrix3d::Identity();  // mounting rotation R
  Eigen::Matrix3d soft_iron = Eigen::Matrix3d::Identity();         // S
  Eigen::Vector3d hard_iron_uT = Eigen::Vector3d::Zero();          // h
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();                 // S·R
  Eigen::Vector3d b_uT = Eigen::Vector3d::Zero();                  // h
  Eigen::Vector3d noise_uT_rms = Eigen::Vector3d::Zero();          // per axis, at the settings in force
  Eigen::Vector3d lsb_uT = Eigen::Vector3d::Zero();                // quantisation step per axis
  double saturation_uT = 0;
  // MMC5983MA: the bridge offset at the current temperature. It cancels in SET/RESET pairs; single
  // readings carry it on top of b_uT.
  std::optional<Eigen::Vector3d> bridge_offset_uT;
  std::optional<Eigen::Vector3d> offset_tempco_uT_per_C;
  std::optional<double> temperature_C;
  // Imperfections beyond the linear model (all zero in the ideal simulation); tempcos are per °C from 25 °C.
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d quadratic_per_uT = Eigen::Vector3d::Zero();
  Eigen::Vector3d cubic_per_uT2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d sensitivity_tempco_per_C = Eigen::Vector3d::Zero();
  Eigen::Vector3d board_offset_tempco_uT_per_C = Eigen::Vector3d::Zero();
  double flicker_corner_hz = 0;
  double sample_jitter_s = 0;
  double board_temperature_C = 25;
  // start_C, drift_C_per_h, warmup_C, warmup_tau_s, swing_C, swing_period_s
  std::array<double, 6> temperature_profile{25, 0, 0, 900, 0, 3600};
  std::optional<double> hysteresis_threshold_uT, hysteresis_offset_uT;  // MMC5983MA
  std::string fault = "none";
  double fault_from_s = 0;
};

void to_json(nlohmann::json& j, const ChipTruth& t);

}  // namespace hh::sensors::sim
