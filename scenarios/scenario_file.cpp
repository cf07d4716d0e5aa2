// SPDX-License-Identifier: MIT
// A scenario file: the [campaign] table, then each [[step]] expanded by the expander of its kind, in order.
#include <algorithm>
#include <cmath>
#include <numeric>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "common/errors.hpp"
#include "common/file_text.hpp"
#include "scenarios/scenario_steps.hpp"

namespace hh::scenarios {
namespace {

// The expander of each step kind (every one of kStepKinds).
void (*expander_of(StepKind kind))(const StepContext&) {
  switch (kind) {
    case StepKind::null_field:
      return expand_null;
    case StepKind::setpoints:
      return expand_setpoints;
    case StepKind::sphere_sweep:
      return expand_sphere_sweep;
    case StepKind::magnitude_steps:
      return expand_magnitude_steps;
    case StepKind::axis_sweeps:
      return expand_axis_sweeps;
    case StepKind::orbit_replay:
      return expand_orbit_replay;
    case StepKind::ambient_check:
      return expand_ambient_check;
  }
  return expand_null;  // unreachable: the switch names every kind
}

}  // namespace

StepTiming step_timing(const TomlSection& step, const StepDefaults& d, double rate_Hz) {
  StepTiming t{step.has("settle_s") ? step.number_in("settle_s", 0, kMaxStepTime_s) : d.settle_s,
               step.has("dwell_s") ? step.number_in("dwell_s", 0, kMaxStepTime_s) : d.dwell_s, 0};
  if (!(t.dwell_s > 0)) step.fail("dwell_s", "must be > 0");
  if (step.has("samples")) {
    t.samples = static_cast<int>(step.integer_in("samples", 1, 1000000));
  } else if (d.samples) {
    t.samples = *d.samples;
  } else {
    const double n = std::floor(t.dwell_s * rate_Hz + 1e-9);
    if (n > 1e6)
      step.fail("dwell_s",
                fmt::format("{:g} s at {:g} Hz is {:g} samples per set point (at most 1e6)", t.dwell_s, rate_Hz, n));
    t.samples = std::max(1, static_cast<int>(n));
  }
  if (t.samples / rate_Hz > t.dwell_s * (1 + 1e-9))
    step.fail(step.has("samples") ? "samples" : "dwell_s",
              fmt::format("{} samples at {} Hz take {} s, longer than the dwell of {} s", t.samples, rate_Hz,
                          t.samples / rate_Hz, t.dwell_s));
  return t;
}

PlannedSetpoint StepContext::planned(SetpointRole role, const Eigen::Vector3d& field_uT, const StepTiming& t) const {
  PlannedSetpoint p;
  p.step_index = index;
  p.step_kind = kind;
  p.role = role;
  p.field_uT = field_uT;
  p.settle_s = t.settle_s;
  p.dwell_s = t.dwell_s;
  p.samples = t.samples;
  p.origin = origin;
  return p;
}

void StepContext::reserve(std::string_view key, double count, double seconds_each) const {
  const double setpoints = budget.setpoints + count;
  const double seconds = budget.seconds + count * seconds_each;
  if (setpoints > kMaxSetpoints)
    step.fail(key, fmt::format("this step's {:g} set points take the campaign to {:g}, more than {:g}", count,
                               setpoints, kMaxSetpoints));
  if (seconds > kMaxCampaign_s)
    step.fail(key, fmt::format("the campaign's settle and dwell add up to {:.1f} days with this step's {:g} set "
                               "points, more than {:g} days",
                               seconds / 86400, count, kMaxCampaign_s / 86400));
  budget.setpoints = setpoints;
  budget.seconds = seconds;
}

void StepContext::add(SetpointRole role, const Eigen::Vector3d& field_uT) const {
  out.push_back(planned(role, field_uT, timing));
}

Scenario parse_scenario(const std::string& text, const std::filesystem::path& file) {
  const TomlDocument doc = TomlDocument::parse(text, file.string());
  const TomlSection root = doc.root();
  Scenario sc;
  sc.file = file;
  sc.text = text;
  const CampaignTable campaign = parse_campaign_table(root.section("campaign"), file, sc);

  ModelCache models(sc.magnetic_model, sc.magnetic_model_dir);
  AmbientSchedule ambient;
  PlanBudget budget;
  const auto steps = root.sections("step");
  if (steps.empty()) root.fail("step", "the scenario has no [[step]]");
  // Nothing but [campaign] and [[step]] at the top: a misspelt table ([[Step]], [[steps]]) or key would
  // otherwise be ignored, and its set points silently missing from the campaign.
  for (const auto& key : root.keys())
    if (key != "campaign" && key != "step")
      throw InputError(fmt::format(
          "{}: unknown top-level key '{}': a scenario has a [campaign] table and [[step]] "
          "tables only{}",
          root.where(key), key, key == "Step" || key == "steps" || key == "STEP" ? " (did you mean [[step]]?)" : ""));
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const TomlSection& s = steps[i];
    const StepKind kind = s.word("kind", kStepKinds);
    const StepContext context{s,
                              static_cast<int>(i),
                              kind,
                              fmt::format("{} (step {}, {})", s.where("kind"), i + 1, to_string(kind)),
                              step_timing(s, campaign.defaults, sc.sample_rate_Hz),
                              campaign,
                              sc.sample_rate_Hz,
                              models,
                              ambient,
                              sc.setpoints,
                              budget};
    expander_of(kind)(context);
    s.reject_unknown();
  }
  if (models.used()) sc.model_epoch = models.get().epoch_year();
  if (ambient.every) {
    // The coils-off set points the schedule inserts, counted before they are.
    const double extra = std::floor(budget.setpoints / *ambient.every) + 2;
    if (budget.setpoints + extra > kMaxSetpoints)
      root.fail("step", fmt::format("the ambient checks every {} set points take the campaign to {:g} set points, "
                                    "more than {:g}",
                                    *ambient.every, budget.setpoints + extra, kMaxSetpoints));
  }
  apply_ambient_schedule(ambient, sc.setpoints);
  if (sc.setpoints.empty()) root.fail("step", "the steps expand to no set point");
  if (sc.planned_s() > kMaxCampaign_s)
    root.fail("step", fmt::format("the campaign's settle and dwell add up to {:.1f} days, more than {:g} days",
                                  sc.planned_s() / 86400, kMaxCampaign_s / 86400));
  return sc;
}

Scenario load_scenario(const std::filesystem::path& file) {
  return parse_scenario(read_text_file(file, "scenario file"), file);
}

std::string thresholds_json(const Scenario& scenario) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [sensor, t] : scenario.thresholds) {
    j[sensor]["model"] = to_string(t.model);
    for (const auto& [check, value] : t.limits) j[sensor][to_string(check)] = value;
  }
  return j.dump();
}

std::vector<double> sample_instants_s(int samples, double dwell_s, double mains_Hz) {
  std::vector<double> t;
  if (samples <= 0) return t;
  double interval = dwell_s / samples;
  if (mains_Hz > 0 && samples > 1) {
    // N periods, N sharing no factor with n: the n instants fall once at each phase k/n. Among the counts within
    // kMainsSpanShortest of the dwell, the one whose phase step N/n (and 2N/n, for the ripple) lies farthest from
    // a whole number: consecutive samples then jump across the period instead of sweeping it slowly, so each
    // part of the dwell sees the whole phase and a trend within the dwell is not confused with the pickup.
    const auto n = static_cast<long>(samples);
    const auto most = static_cast<long>(std::floor(dwell_s * mains_Hz + 1e-9));
    const auto least = std::max(1L, static_cast<long>(std::ceil(kMainsSpanShortest * dwell_s * mains_Hz - 1e-9)));
    const auto spread = [n](long periods) {
      const auto off_whole = [n](long m) {
        const long r = m % n;
        return static_cast<double>(std::min(r, n - r)) / static_cast<double>(n);
      };
      return std::min(off_whole(periods), off_whole(2 * periods));
    };
    long best = 0;
    for (long periods = most; periods >= least; --periods)
      if (std::gcd(periods, n) == 1 && (best == 0 || spread(periods) > spread(best) + 1e-12)) best = periods;
    if (best > 0) interval = static_cast<double>(best) / (mains_Hz * samples);
  }
  for (int k = 0; k < samples; ++k) t.push_back(k * interval);
  return t;
}

}  // namespace hh::scenarios
