// SPDX-License-Identifier: MIT
#pragma once
// A calibration read back — for `harness apply`, `harness calibration export` and the magnetometer reference of
// `harness characterize` alike: the JSON of `harness calibrate --json` (or of `harness calibration export
// --format json`, or a bare {"Kc", "bc"}), or one model of one sensor in a campaign's results.json.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "vocabulary/model.hpp"

namespace hh::calib_io {

struct TemperatureTerms {
  double reference_C = 0;  // T0
  Eigen::Matrix3d Kc_per_C = Eigen::Matrix3d::Zero();
  Eigen::Vector3d bc_per_C = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sigma_Kc_per_C = Eigen::Matrix3d::Zero();
  Eigen::Vector3d sigma_bc_per_C = Eigen::Vector3d::Zero();
};

// One on-board disturbance channel of a calibration fitted with --disturbance-columns (calib/disturbance_fit.hpp):
// raw − mⱼ·iⱼ − rⱼ·sⱼ is what the sensor reads with the channel off, in its raw frame.
struct DisturbanceTerm {
  std::string name;  // the column of the currents (A)
  Eigen::Vector3d coupling_uT_per_A = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_uT_per_A = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> remanence_uT;  // after a positive current, while off
  Eigen::Vector3d sigma_remanence_uT = Eigen::Vector3d::Zero();
  double zero_tolerance_A = 0;  // |i| at most this is off
};

// One model of one sensor in a campaign's results.json as the campaign scored it, with its total σ and the σ of
// each line of its uncertainty budget (budget.MODEL[].sigma_Kc, sigma_bc): what `harness compare` needs to count
// two runs' common lines once. The scalar models' parameters are their symmetric gauge (free of the alignment
// rotation a magnitude fit cannot determine), the vector and joint models' R·Kc = Kc, R·bc = bc.
struct CampaignParameters {
  bool symmetric_gauge = false;
  Eigen::Matrix3d Kc = Eigen::Matrix3d::Identity();
  Eigen::Vector3d bc = Eigen::Vector3d::Zero();  // µT
  Eigen::Matrix3d sigma_total_Kc = Eigen::Matrix3d::Zero();
  Eigen::Vector3d sigma_total_bc = Eigen::Vector3d::Zero();  // µT
  struct Line {
    std::string source;  // a budget line's source (metrology's kSources); "total" is not kept
    Eigen::Matrix3d sigma_Kc = Eigen::Matrix3d::Zero();
    Eigen::Vector3d sigma_bc = Eigen::Vector3d::Zero();
    bool stated = true;  // false: a results.json from before the lines' σ were written (none known)
  };
  std::vector<Line> lines;
};

struct LoadedCalibration {
  std::optional<Model> model;  // absent for a bare {"Kc", "bc"} (or an export of one: "model": "?")
  Eigen::Matrix3d Kc = Eigen::Matrix3d::Identity();
  Eigen::Vector3d bc = Eigen::Vector3d::Zero();  // µT
  Eigen::Matrix3d sigma_Kc = Eigen::Matrix3d::Zero();
  Eigen::Vector3d sigma_bc = Eigen::Vector3d::Zero();
  std::optional<TemperatureTerms> temperature;
  std::vector<DisturbanceTerm> disturbances;  // in the order of the calibration's disturbance_columns
  std::string sensor;         // the sensor it is of: results.json's, or the caller's for one calibration ("": none)
  std::string source;         // "cal.json", or "results.json (sensors.rm3100.calibration.vector)"
  std::string file_sha256;    // of the calibration file itself
  nlohmann::json provenance;  // software_version, git_revision, input, created_utc when the file has them
  // A campaign's results.json only: the model as scored (null σ: the campaign has no budget for it) and the
  // file's run block (scenario, cage_sha256, started_utc, ...).
  std::optional<CampaignParameters> campaign;
  nlohmann::json run;

  // h = (Kc + ΔT·Kc_per_C)·raw + bc + ΔT·bc_per_C, ΔT = T − T0 (ΔT = 0 without temperature terms).
  [[nodiscard]] Eigen::Matrix3d Kc_at(double temperature_C) const;
  [[nodiscard]] Eigen::Vector3d bc_at(double temperature_C) const;
  [[nodiscard]] std::vector<std::string> disturbance_names() const;
  // raw less the disturbances: current_A one per term, state the remanence state sⱼ (±1 or 0) one per term.
  [[nodiscard]] Eigen::Vector3d undisturbed(const Eigen::Vector3d& raw, const Eigen::VectorXd& current_A,
                                            const Eigen::VectorXd& state) const;
  // The model's text, "?" when the file names none (as the exports write it).
  [[nodiscard]] const char* model_text() const { return model ? to_string(*model) : "?"; }
};

// What a sensor or model named by the caller means for a file that holds one calibration: a user's --sensor
// there is a mistake (refused), while a caller that always knows which sensor it reads takes the file as that
// sensor's calibration.
enum class SingleCalibration { refuse_selection, belongs_to_sensor };

// Throws InputError naming the file and key for a missing file, bad JSON, a missing or malformed key, a
// non-finite or singular Kc, an unknown sensor or model, or a calibration the campaign refused. `sensor` may
// be empty when results.json holds one sensor; `model` defaults to "vector" for results.json.
[[nodiscard]] LoadedCalibration load_calibration(const std::string& path, const std::string& sensor,
                                                 const std::string& model,
                                                 SingleCalibration single = SingleCalibration::refuse_selection);

// The sensors a campaign's results.json holds, in its order; InputError naming the file (and line) for a file
// that is not JSON or not a campaign's.
[[nodiscard]] std::vector<std::string> campaign_sensors(const std::string& path);
// A campaign's results.json as a document (its run block, verdicts, accuracy), the same errors.
[[nodiscard]] nlohmann::json campaign_document(const std::string& path);

}  // namespace hh::calib_io
