// SPDX-License-Identifier: MIT
#pragma once
// One sensor's samples sorted for the analysis: flagged samples counted and set aside, the ambient checks
// averaged, the drift removed when the checks show one, and the rest split by the role of their set point.
#include <map>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "analysis/run_analysis.hpp"
#include "analysis/run_record.hpp"
#include "calib/types.hpp"

namespace hh::analysis {

struct SensorSamples {
  calib::Samples fit_raw, fit_cmd, hold_raw, hold_cmd;  // 3×N: readings (µT, uncalibrated) and commanded fields
  std::vector<int> hold_setpoint;                       // set point of each hold-out column
  // Per fit column, the |B| the scalar fits hold it to: the scalar reference's reading of its set point where
  // there is one, else |commanded|.
  Eigen::VectorXd fit_mag;
  std::map<int, std::vector<Eigen::Vector3d>> raw_by_setpoint;  // every unflagged sample, drift removed
  std::map<int, std::vector<double>> t_by_setpoint;             // the clock time of each of them (s)
  std::map<int, Eigen::Vector3d> ambient_raw;                   // ambient checks: mean reading
  std::size_t n = 0;
  FlaggedCounts flagged;
  std::optional<double> drift_p;  // χ² p of "the ambient checks agree within their noise"
  int drift_degree = 0;           // degree of the drift model removed from the samples (0: none)
  double drift_correction_max_uT = 0;
};

// `commanded`: the commanded field per set point where it is not the recorded one (computed from the supplies'
// read-back currents); the recorded commanded_uT elsewhere.
// `correct_drift` false: the samples as recorded (a model of the ambient's own drift, the joint fit's, follows it).
[[nodiscard]] SensorSamples sort_samples(const std::vector<store::SampleRecord>& samples, const RunRecord& run,
                                         const std::map<int, Eigen::Vector3d>& commanded = {},
                                         bool correct_drift = true);

}  // namespace hh::analysis
