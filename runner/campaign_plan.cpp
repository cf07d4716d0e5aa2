// SPDX-License-Identifier: MIT
// What a session runs: a new run's inputs, or a resumed run's as its store recorded them, and the metadata
// that records them.
#include <chrono>
#include <map>

#include <fmt/format.h>

#include "cage/current_plan.hpp"
#include "cage/sim/default_cage.hpp"
#include "common/errors.hpp"
#include "common/file_text.hpp"
#include "common/sha256.hpp"
#include "common/time_format.hpp"
#include "common/toml_config.hpp"
#include "common/version.hpp"
#include "runner/campaign_session.hpp"
#include "runner/model_ambient.hpp"

namespace hh::runner {

std::string now_utc() { return utc_iso8601(std::chrono::system_clock::now()); }

store::Vec3 v3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

namespace {

// run_meta "realtime" ("true": paced by the wall clock, as every lab run is) and "mode".
constexpr const char* kTrue = "true";
std::string realtime_text(const RunPlan& plan) { return plan.realtime || !plan.sim ? kTrue : "false"; }
std::string mode_text(const RunPlan& plan) { return to_string(plan.sim ? RunMode::sim : RunMode::lab); }

}  // namespace

void check_feasible(const RunPlan& plan) {
  for (std::size_t i = 0; i < plan.scenario.setpoints.size(); ++i) {
    const auto& p = plan.scenario.setpoints[i];
    if (p.coils_off) continue;
    try {
      (void)cage::plan_field(plan.cage, p.field_uT);
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}: set point {} is outside the cage's limits: {}", p.origin, i, e.what()));
    }
  }
}

RunPlan plan_new_run(const RunRequest& r) {
  RunPlan plan;
  plan.scenario = scenarios::load_scenario(r.scenario_file);
  plan.sim = r.sim;
  plan.seed = r.seed;
  plan.realtime = r.realtime;
  const auto cage_file = r.cage_file ? r.cage_file : plan.scenario.cage_file;
  if (cage_file) {
    plan.cage_path = cage_file->string();
    plan.cage_text = read_text_file(*cage_file, "cage configuration");
    plan.cage = cage::parse_cage_config(TomlDocument::parse(plan.cage_text, plan.cage_path));
    resolve_ambient(plan.cage);
  } else if (r.sim) {
    plan.cage_path = std::string(cage::sim::default_cage_name);
    plan.cage_text = std::string(cage::sim::default_cage_toml());
    plan.cage = cage::sim::default_cage_config();
  } else {
    throw InputError(fmt::format("{}: a lab run needs a cage configuration: give --cage FILE or [campaign] cage",
                                 r.scenario_file.string()));
  }
  if (r.sim)
    plan.sim_config = choose_campaign_sim_config(r.sim_config, r.sim_profile);
  else if (r.sim_config || r.sim_profile)
    throw InputError(r.sim_config ? "--sim-config needs --sim" : "--sim-profile needs --sim");
  return plan;
}

RunPlan plan_resumed_run(const store::RunStore& store) {
  namespace key = store::meta_key;
  const auto meta = store.all_meta();
  auto get = [&](std::string_view k) {
    const auto it = meta.find(std::string(k));
    if (it == meta.end())
      throw InputError(fmt::format("{}: run metadata lacks '{}': cannot resume", store.dir().string(), k));
    return it->second;
  };
  auto get_or = [&](std::string_view k, const char* fallback) {
    const auto it = meta.find(std::string(k));
    return it == meta.end() ? std::string(fallback) : it->second;
  };
  const std::string where = (store.dir() / "run.sqlite").string() + ": run_meta";
  const std::string status = get(key::status);
  if (required(parse_run_status(status), where + " 'status'", "run status", status) == RunStatus::complete)
    throw InputError(fmt::format("{}: the run is complete; nothing to resume (harness report regenerates its report)",
                                 store.dir().string()));
  RunPlan plan;
  plan.scenario = scenarios::parse_scenario(get(key::scenario_text), get(key::scenario_path));
  plan.cage_path = get(key::cage_path);
  plan.cage_text = get(key::cage_text);
  plan.cage = cage::parse_cage_config(TomlDocument::parse(plan.cage_text, plan.cage_path));
  resolve_ambient(plan.cage);
  const std::string mode = get(key::mode);
  plan.sim = required(parse_run_mode(mode), where + " 'mode'", "run mode", mode) == RunMode::sim;
  plan.realtime = get_or(key::realtime, "false") == kTrue;
  plan.seed = std::stoull(get(key::seed));
  if (plan.sim)
    plan.sim_config = parse_campaign_sim_config(get_or(key::sim_config_text, ""), get_or(key::sim_config_path, ""));
  if (static_cast<int>(plan.scenario.setpoints.size()) != std::stoi(get(key::setpoints_planned)))
    throw InputError(fmt::format("{}: the stored scenario now expands to {} set points, not {}: cannot resume",
                                 store.dir().string(), plan.scenario.setpoints.size(), get(key::setpoints_planned)));
  return plan;
}

std::string difference_from_stored(const store::RunStore& stored, const RunPlan& plan) {
  std::map<std::string, std::string> meta;
  try {
    meta = stored.all_meta();
  } catch (const std::exception& e) {
    return fmt::format("its metadata cannot be read ({})", e.what());
  }
  namespace key = store::meta_key;
  auto value = [&](std::string_view k) {
    const auto it = meta.find(std::string(k));
    return it == meta.end() ? std::string("(none)") : it->second;
  };
  const std::string name = value(key::scenario_name);
  if (value(key::scenario_sha256) != sha256_hex(plan.scenario.text))
    return fmt::format("it is a run of another scenario ('{}', or the same file since changed)", name);
  if (value(key::cage_sha256) != sha256_hex(plan.cage_text)) return "its cage configuration differs";
  if (value(key::mode) != mode_text(plan)) return fmt::format("it is a {} run", value(key::mode));
  if (value(key::seed) != std::to_string(plan.seed)) return fmt::format("its seed is {}", value(key::seed));
  if (value(key::realtime) != realtime_text(plan)) return "its --realtime differs";
  if (plan.sim && value(key::sim_config_sha256) != sha256_hex(plan.sim_config.text))
    return "its simulation configuration differs";
  return "";
}

void write_run_metadata(store::RunStore& store, const RunPlan& plan) {
  namespace key = store::meta_key;
  const auto& sc = plan.scenario;
  store.set_meta(key::scenario_name, sc.name);
  store.set_meta(key::scenario_description, sc.description);
  store.set_meta(key::scenario_path, sc.file.string());
  store.set_meta(key::scenario_text, sc.text);
  store.set_meta(key::scenario_sha256, sha256_hex(sc.text));
  store.set_meta(key::cage_path, plan.cage_path);
  store.set_meta(key::cage_text, plan.cage_text);
  store.set_meta(key::cage_sha256, sha256_hex(plan.cage_text));
  store.set_meta(key::mode, mode_text(plan));
  store.set_meta(key::realtime, realtime_text(plan));
  store.set_meta(key::seed, std::to_string(plan.seed));
  if (plan.sim) {
    store.set_meta(key::sim_config_path, plan.sim_config.file);
    store.set_meta(key::sim_config_text, plan.sim_config.text);
    store.set_meta(key::sim_config_sha256, sha256_hex(plan.sim_config.text));
    store.set_meta(key::sim_profile, plan.sim_config.profile);
    store.set_meta(key::sim_profile_sha256, sha256_hex(plan.sim_config.text));
  }
  store.set_meta(key::software_version, std::string(version_number()));
  store.set_meta(key::git_revision, std::string(git_revision()));
  store.set_meta(key::magnetic_model, sc.magnetic_model);
  store.set_meta(key::magnetic_model_epoch, sc.model_epoch ? fmt::format("{}", *sc.model_epoch) : "");
  store.set_meta(key::setpoints_planned, std::to_string(sc.setpoints.size()));
  store.set_meta(key::thresholds, scenarios::thresholds_json(sc));
  store.set_meta(key::mains_hz, fmt::format("{}", sc.mains_Hz));
  store.set_meta(key::started_utc, now_utc());
  store.set_meta(key::status, to_string(RunStatus::running));
}

}  // namespace hh::runner
