// SPDX-License-Identifier: MIT
#pragma once
// A campaign scenario (TOML, shipped in scenarios/*.toml; format in docs/file-formats.md, "Scenario files"), and its
// expansion into the set points the runner commands, in order.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vocabulary/check_name.hpp"
#include "vocabulary/model.hpp"
#include "vocabulary/run_words.hpp"
#include "vocabulary/sensor_kind.hpp"

namespace hh::scenarios {

// Bounds a scenario's timing is checked against (docs/file-formats.md): no chip in the harness samples faster
// than 10 kHz, a sample more than 1000 s apart from the next is not a dwell, one settle or dwell is at most a
// day, and a whole campaign at most 30 days (a longer one is a typo such as settle_s = 1e300, or an unattended
// cage left energised for a month), and at most a million set points (30 days at 2.6 s per set point; each
// planned set point is about half a kilobyte before a sample is taken).
inline constexpr double kMinSampleRate_Hz = 1e-3;
inline constexpr double kMaxSampleRate_Hz = 1e4;
inline constexpr double kMaxStepTime_s = 86400;
inline constexpr double kMaxCampaign_s = 30 * 86400.0;
inline constexpr double kMaxSetpoints = 1e6;

// A magnetometer the campaign reads, with its settings.
struct SensorPlan {
  SensorKind sensor = SensorKind::rm3100;
  int address = 0;         // 7-bit I2C address (RM3100 0x20–0x23, MMC5983MA 0x30)
  int cycle_count = 200;   // RM3100
  int bandwidth_Hz = 100;  // MMC5983MA: 100, 200, 400 or 800
  bool set_reset = true;   // MMC5983MA: SET/RESET offset cancellation per sample pair
};

// Pass/fail thresholds for one sensor; each optional.
struct Thresholds {
  Model model = Model::vector;         // the calibration the checks judge (one of kCampaignModels)
  std::map<CheckName, double> limits;  // magnitude_rms_uT, vector_rms_uT, angle_rms_deg, coverage_min, ...
  std::string where;                   // FILE:LINE of `model`, for a refusal that needs the whole campaign
};

// A scalar (total-field) reference magnetometer in the cage ([campaign.reference]): its |B| is read at every set
// point of the campaign and recorded beside the samples (docs/cage-uncertainty.md).
struct ReferencePlan {
  // The connection spec, as `harness characterize --reference scalar:SPEC` takes it (without "scalar:"):
  // serial:DEVICE?baud=...&column=...&unit=...&sigma_nT=... or sim?noise_nT=...&seed=... . Checked by the runner
  // (the spec parser lives with the instrument's driver), which names `where` in its refusals.
  std::string connection;
  std::string where;  // "FILE:LINE: key 'campaign.reference.connection'"
  int readings = 3;   // per set point, averaged
  // The reference's own calibration, relative 1σ (common to every reading): its absolute accuracy over |B|.
  double scale_sigma = 0;
  // Set points whose commanded |B| is below this get no reading: total-field instruments lose lock in weak
  // fields (an Overhauser's range starts near 10–20 µT), e.g. at a null step.
  double min_field_uT = 10;
};

// One commanded state of the cage.
struct PlannedSetpoint {
  int step_index = 0;
  StepKind step_kind = StepKind::null_field;
  SetpointRole role = SetpointRole::check;
  Eigen::Vector3d field_uT = Eigen::Vector3d::Zero();  // cage frame
  bool coils_off = false;                              // ambient check: outputs off
  std::optional<double> orbit_t_s;
  double settle_s = 0;
  double dwell_s = 0;
  int samples = 0;     // per sensor
  std::string origin;  // "FILE:LINE (step N, kind)": named in every refusal about this set point
};

struct Scenario {
  // Settle + dwell over every set point: the planned duration, without ramps and bus time.
  [[nodiscard]] double planned_s() const {
    double total = 0;
    for (const auto& p : setpoints) total += p.settle_s + p.dwell_s;
    return total;
  }
  std::string name, description;
  std::filesystem::path file;
  std::string text;                                // the file as read, for the run record
  std::optional<std::filesystem::path> cage_file;  // resolved against the scenario's directory
  double sample_rate_Hz = 0;
  // The lab's mains frequency (50 or 60 Hz; 0: none to average). Each dwell's samples then span a whole number of
  // its periods with their instants spread over its phase, so that pickup and ripple average out of the dwell mean
  // instead of aliasing into it (sample_instants_s); the settle check removes the mains within a dwell before it
  // compares the dwell's thirds (docs/file-formats.md).
  double mains_Hz = 50;
  std::vector<SensorPlan> sensors;
  std::map<std::string, Thresholds> thresholds;  // by sensor name
  std::string magnetic_model = "wmm2025";
  std::optional<std::filesystem::path> magnetic_model_dir;
  std::optional<double> model_epoch;  // epoch of the model used, when one was used
  std::vector<PlannedSetpoint> setpoints;
  std::string bus;                         // lab: "mcp2221" (default) or "i2c-dev:/dev/i2c-N"
  std::string bridge_serial;               // lab: the MCP2221A's serial number (empty: the only one)
  std::optional<ReferencePlan> reference;  // [campaign.reference]
};

// The shortest span of whole mains periods a dwell's instants may cover, as a fraction of the dwell.
inline constexpr double kMainsSpanShortest = 0.85;
// The sample instants of a dwell of `samples` samples over `dwell_s`, from its start (s). Without mains (0): evenly,
// dwell/n apart. With mains f: n·Δ = N/f for a whole number of periods N in [0.85·dwell·f, dwell·f] that shares no
// factor with n, so that the instants fall at the n phases k/n of the mains (and its harmonics average too); of
// those, the N whose steps N/n and 2N/n lie farthest from a whole number (ties: the largest N), so that each third
// of the dwell is spread over the phase too. A dwell shorter than a period is sampled evenly.
[[nodiscard]] std::vector<double> sample_instants_s(int samples, double dwell_s, double mains_Hz);

// Parses and expands a scenario file. Every error is hh::InputError naming FILE:LINE and the key
// (unknown keys, wrong types, impossible values, unknown sensors, an orbit or model outside its range).
[[nodiscard]] Scenario load_scenario(const std::filesystem::path& file);
[[nodiscard]] Scenario parse_scenario(const std::string& text, const std::filesystem::path& file);

// The thresholds as the run store keeps them (JSON text), e.g. {"rm3100": {"model": "vector", "vector_rms_uT":
// 0.05}}.
[[nodiscard]] std::string thresholds_json(const Scenario& scenario);

}  // namespace hh::scenarios
