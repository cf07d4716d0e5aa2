// SPDX-License-Identifier: MIT
#pragma once
// The parts of parse_scenario (scenario_file.cpp): the [campaign] table, and one expander per step kind that
// turns a [[step]] into planned set points. Errors are hh::InputError naming FILE:LINE and the key.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/toml_config.hpp"
#include "scenarios/magnetic_field_model.hpp"
#include "scenarios/scenario.hpp"

namespace hh::scenarios {

// [campaign.defaults]: a step's settle, dwell and samples when it gives none.
struct StepDefaults {
  double settle_s = 0.2;
  double dwell_s = 0.2;
  std::optional<int> samples;
};

// What the [campaign] table gives the steps.
struct CampaignTable {
  StepDefaults defaults;
  double default_holdout = 0.2;  // share of a sphere sweep's directions held out of the fit
};

// Fills the scenario's campaign fields (name, cage, rate, model, bus, sensors, thresholds).
[[nodiscard]] CampaignTable parse_campaign_table(const TomlSection& campaign, const std::filesystem::path& file,
                                                 Scenario& scenario);

// Settle, dwell and samples of a step (or the campaign defaults), checked against the sample rate.
struct StepTiming {
  double settle_s, dwell_s;
  int samples;
};
[[nodiscard]] StepTiming step_timing(const TomlSection& step, const StepDefaults& defaults, double rate_Hz);

// The magnetic model, opened the first time a step needs it.
class ModelCache {
 public:
  ModelCache(std::string name, std::optional<std::filesystem::path> dir)
      : name_(std::move(name)), dir_(std::move(dir)) {}
  const MagneticFieldModel& get() {
    if (!model_) model_ = MagneticFieldModel::open(name_, dir_);
    return *model_;
  }
  [[nodiscard]] bool used() const { return model_.has_value(); }

 private:
  std::string name_;
  std::optional<std::filesystem::path> dir_;
  std::optional<MagneticFieldModel> model_;
};

// `ambient_check` with `every = N`: coils off before the first set point, after every N and after the last.
struct AmbientSchedule {
  std::optional<int> every;
  std::optional<PlannedSetpoint> off;  // the coils-off set point inserted
};

// What the steps expanded so far plan.
struct PlanBudget {
  double setpoints = 0;
  double seconds = 0;
};

// One [[step]] being expanded.
struct StepContext {
  const TomlSection& step;
  int index = 0;       // 0-based, in file order
  StepKind kind;       // the step's kind
  std::string origin;  // "FILE:LINE (step N, kind)"
  StepTiming timing;   // step_timing of the step
  const CampaignTable& campaign;
  double sample_rate_Hz = 0;
  ModelCache& models;
  AmbientSchedule& ambient;
  std::vector<PlannedSetpoint>& out;
  PlanBudget& budget;

  // Before a step builds its set points: `count` of them, of `seconds_each` of settle and dwell, must keep the
  // campaign within kMaxSetpoints and kMaxCampaign_s, or the step is refused at `key` — counted, not built (an
  // orbit replay of ten million points took 72 s and 4.8 GB before the 30-day check refused it).
  void reserve(std::string_view key, double count, double seconds_each) const;

  // A set point of this step at `field_uT` with the step's timing.
  [[nodiscard]] PlannedSetpoint planned(SetpointRole role, const Eigen::Vector3d& field_uT,
                                        const StepTiming& t) const;
  void add(SetpointRole role, const Eigen::Vector3d& field_uT) const;
};

// The expanders, one per step kind (`kind = "..."`).
void expand_null(const StepContext& c);             // one zero-field check
void expand_setpoints(const StepContext& c);        // fields_uT: listed fields, checks
void expand_magnitude_steps(const StepContext& c);  // direction, magnitudes_uT: checks along one direction
void expand_axis_sweeps(const StepContext& c);      // magnitude(s)_uT: ± each axis, checks
void expand_sphere_sweep(const StepContext& c);     // directions, magnitude: fit and holdout directions
void expand_orbit_replay(const StepContext& c);     // [step.orbit] and sampling: the field along an orbit
void expand_ambient_check(const StepContext& c);    // coils off, once or (every = N) scheduled

// Inserts the scheduled coils-off set points around and between `setpoints`.
void apply_ambient_schedule(const AmbientSchedule& schedule, std::vector<PlannedSetpoint>& setpoints);

}  // namespace hh::scenarios
