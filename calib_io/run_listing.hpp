// SPDX-License-Identifier: MIT
#pragma once
// The runs of a test programme (`harness runs`, the Python module's runs): every run directory under the given
// directories, newest first, with each sensor's key parameters read from its results.json through the one reader
// of calibrations (load_calibration).
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace hh::calib_io {

struct ListedSensor {
  std::string name;
  std::string verdict;                                // results.json's sensors.NAME.verdict
  std::string model;                                  // accuracy_claim_model (vector when the file names none)
  std::optional<Eigen::Vector3d> Kc_diagonal, bc_uT;  // absent when the model was refused
  std::optional<double> vector_U95_uT;
  std::string note;  // why a parameter is absent ("refused: ...")
};

struct ListedRun {
  std::string dir;
  bool reported = false;  // has a results.json; else only a run.sqlite (`harness report DIR` makes one)
  std::string scenario, started_utc, status, verdict, mode, cage_sha256;
  std::vector<ListedSensor> sensors;
};

// Each directory is a run (results.json or run.sqlite in it) or is searched below for runs (symbolic links not
// followed). Newest first by started_utc (unreported runs last), then by directory. InputError naming the
// directory or file: one that does not exist, a results.json that cannot be read.
[[nodiscard]] std::vector<ListedRun> list_runs(const std::vector<std::string>& dirs);

// {"runs": [{"dir", "reported", "scenario", "started_utc", "status", "verdict", "mode", "cage_sha256",
// "sensors": {NAME: {"verdict", "model", "Kc_diagonal", "bc_uT", "vector_U95_uT", "note"}}}]}
[[nodiscard]] nlohmann::json runs_json(const std::vector<ListedRun>& runs);
// One record per run and sensor (a run without sensors: one with sensor ""), flat, for pandas and CSV: dir,
// scenario, started_utc, status, verdict, mode, sensor, sensor_verdict, model, Kc_xx, Kc_yy, Kc_zz, bc_x_uT,
// bc_y_uT, bc_z_uT, vector_U95_uT (null where absent).
[[nodiscard]] nlohmann::ordered_json runs_records(const std::vector<ListedRun>& runs);
inline constexpr const char* kRunsColumns[] = {
    "dir",   "scenario", "started_utc", "status", "verdict", "mode",    "sensor",  "sensor_verdict",
    "model", "Kc_xx",    "Kc_yy",       "Kc_zz",  "bc_x_uT", "bc_y_uT", "bc_z_uT", "vector_U95_uT"};

}  // namespace hh::calib_io
