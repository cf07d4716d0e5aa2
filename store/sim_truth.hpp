// SPDX-License-Identifier: MIT
#pragma once
// The simulator's ground truth of a simulated run, kept in run.sqlite (table sim_truth, one JSON document per
// key: "cage", "sensor.<name>") apart from the measurements, so that the harness itself can be scored.
// to_entries / from_entries are the one reader and writer of that JSON.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace hh::store {

// The simulated cage: B_true = C_true·diag(supply_gain)·I + ambient(t), against what the harness was told.
struct CageTruth {
  std::uint64_t seed = 0;
  Eigen::Matrix3d coil_matrix_uT_per_A = Eigen::Matrix3d::Zero();  // the simulated cage's C_true
  Eigen::Vector3d ambient_base_uT = Eigen::Vector3d::Zero();       // true ambient without drift
  Eigen::Vector3d ambient_offset_uT = Eigen::Vector3d::Zero();     // true minus configured ambient
  double ambient_drift_amplitude_uT = 0;
  double ambient_drift_period_s = 0;
  Eigen::Vector3d supply_gain = Eigen::Vector3d::Ones();  // true current / set current, per axis
  // What the harness believes (the cage file); the scoring compares the sensor as seen through it.
  // Both absent in records that predate them.
  std::optional<Eigen::Matrix3d> configured_coil_matrix_uT_per_A;
  std::optional<Eigen::Vector3d> configured_ambient_uT;
  // The simulator's further parameters (imperfections beyond the linear model: ambient steps and random
  // walk, mains pickup, eddy currents, supply errors, ...), kept verbatim as a JSON object for inspection.
  nlohmann::json details = nlohmann::json::object();
};

// One simulated chip: its driver's µT reading = K·B_true + b_uT plus noise and quantisation, B_true the true
// field in the cage frame. K, b_uT are the chip's own truth (what a perfect cage would let a calibration find).
struct SensorTruth {
  std::string name;  // rm3100, mmc5983
  int address = 0;   // I2C address
  std::uint64_t seed = 0;
  Eigen::Matrix3d sensor_from_cage = Eigen::Matrix3d::Identity();  // mounting rotation R
  Eigen::Matrix3d soft_iron = Eigen::Matrix3d::Identity();         // S
  Eigen::Vector3d hard_iron_uT = Eigen::Vector3d::Zero();
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  // S·R
  Eigen::Vector3d b_uT = Eigen::Vector3d::Zero();
  Eigen::Vector3d noise_uT_rms = Eigen::Vector3d::Zero();  // chip noise per axis at the settings in force
  Eigen::Vector3d lsb_uT = Eigen::Vector3d::Zero();        // quantisation step per axis
  double saturation_uT = 0;
  // Per-sample noise of a reading (chip noise and quantisation, averaged over the axes, SET/RESET pairs
  // included): what a calibration's residual should come down to.
  std::optional<double> noise_uT;
  std::optional<Eigen::Vector3d> bridge_offset_uT;  // MMC5983MA: cancels in SET/RESET pairs
  std::optional<Eigen::Vector3d> offset_tempco_uT_per_C;
  std::optional<double> temperature_C;
  std::string fault = "none";
  double fault_from_s = 0;
  // The simulator's further draws (population, nonlinearity, temperature coefficients, position, the coil
  // matrix at the sensor, ...), kept verbatim as a JSON object.
  nlohmann::json details = nlohmann::json::object();
};

// The ideal calibration h = Kc·raw + bc of a reading raw = K·B + b: Kc = K⁻¹, bc = −K⁻¹·b.
struct IdealCalibration {
  Eigen::Matrix3d Kc = Eigen::Matrix3d::Identity();
  Eigen::Vector3d bc = Eigen::Vector3d::Zero();
};
[[nodiscard]] IdealCalibration ideal_calibration(const Eigen::Matrix3d& K, const Eigen::Vector3d& b);

struct SimTruth {
  std::optional<CageTruth> cage;
  std::vector<SensorTruth> sensors;
  [[nodiscard]] bool empty() const { return !cage && sensors.empty(); }
  [[nodiscard]] const SensorTruth* sensor(std::string_view name) const;  // nullptr when not simulated
};

inline constexpr std::string_view kCageTruthKey = "cage";
inline constexpr std::string_view kSensorTruthPrefix = "sensor.";

// The sim_truth rows: key → JSON text.
[[nodiscard]] std::map<std::string, std::string> to_entries(const SimTruth& truth);
// hh::InputError naming the key and what is wrong for malformed JSON or a missing key; unknown keys are
// ignored.
[[nodiscard]] SimTruth from_entries(const std::map<std::string, std::string>& entries);

}  // namespace hh::store
