// SPDX-License-Identifier: MIT
#pragma once
// Two campaigns' calibrations of the same sensors compared with their uncertainties (`harness compare`, the
// Python module's compare): did the magnetometer move between them (before and after a vibration test)?
// Each run's calibration is read through load_calibration (its results.json); the difference of every parameter
// gets the σ of the difference, in which the budget lines both runs share (the same cage file: its coil matrix
// and supplies' statement) cancel as far as the two runs' sensitivities to them agree (docs/compare.md).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calib_io/calibration_file.hpp"

namespace hh::calib_io {

// The budget lines of the cage's own statement: the same error in every run on one cage file.
inline constexpr const char* kCommonCageLines[] = {"cage_coil_matrix", "supply_current"};

struct ParameterChange {
  std::string name;  // Kc_xx ... Kc_zz (row, column), bc_x, bc_y, bc_z
  std::string unit;  // "" (Kc) or "uT"
  double a = 0, b = 0, difference = 0;
  double sigma = 0;  // of the difference
  double z = 0;      // difference / sigma (0 where sigma = 0 and the difference too)
};

struct SensorComparison {
  std::string sensor;
  std::string model;
  bool symmetric_gauge = false;
  std::vector<ParameterChange> parameters;  // 9 Kc (row-major; the symmetric gauge's upper triangle: 6), then 3 bc
  double chi2 = 0;
  int dof = 0;
  double chi2_p = 1;
  bool changed = false;                   // chi2_p < the threshold
  std::vector<std::string> largest;       // up to three names, largest |z| first
  std::vector<std::string> common_lines;  // the lines counted once (empty: none)
  LoadedCalibration a, b;
};

struct RunComparison {
  std::string run_a, run_b;  // the directories
  std::string cage_sha256_a, cage_sha256_b;
  bool same_cage = false;  // both recorded the same cage file hash (run.cage_sha256)
  double fail_p = 0.01;
  std::vector<SensorComparison> sensors;  // the sensors of both runs, by name
  [[nodiscard]] bool any_changed() const;
};

struct CompareOptions {
  std::string model = "vector";  // a key of results.json's calibration
  double fail_p = 0.01;          // "changed" when the χ² p is below this
};

// Throws InputError naming the path or key: a missing directory or results.json, a model absent from a run, no
// sensor in both, a calibration without a total σ.
[[nodiscard]] RunComparison compare_runs(const std::string& run_a, const std::string& run_b,
                                         const CompareOptions& options);

// {"run_a", "run_b", "same_cage", "cage_sha256_a", "cage_sha256_b", "fail_p", "sensors": {NAME: {"model",
// "verdict": "unchanged"|"changed", "chi2", "dof", "chi2_p", "largest", "common_lines", "symmetric_gauge",
// "parameters": [{"name", "unit", "a", "b", "difference", "sigma", "z"}, ...]}}}.
[[nodiscard]] nlohmann::json comparison_json(const RunComparison& c);
// A self-contained HTML page: per sensor the verdict, and the two calibrations side by side with the changes.
[[nodiscard]] std::string comparison_html(const RunComparison& c);

}  // namespace hh::calib_io
