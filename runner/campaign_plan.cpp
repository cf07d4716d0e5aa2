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
  const auto meta = store.all_meta();
  auto get = [&](const char* key) {
    const auto it = meta.find(key);
    if (it == meta.end())
      throw InputError(fmt::format("{}: run metadata lacks '{}': cannot resume", store.dir().string(), key));
    return it->second;
  };
  const std::string status = get("status");
  if (status == "complete")
    throw InputError(fmt::format("{}: the run is complete; nothing to resume (harness report regenerates its report)",
                                 store.dir().string()));
  RunPlan plan;
  plan.scenario = scenarios::parse_scenario(get("scenario_text"), get("scenario_path"));
  plan.cage_path = get("cage_path");
  plan.cage_text = get("cage_text");
  plan.cage = cage::parse_cage_config(TomlDocument::parse(plan.cage_text, plan.cage_path));
  resolve_ambient(plan.cage);
  plan.sim = get("mode") == "sim";
  plan.realtime = meta.count("realtime") && meta.at("realtime") == "true";
  plan.seed = std::stoull(get("seed"));
  if (plan.sim)
    plan.sim_config = parse_campaign_sim_config(meta.count("sim_config_text") ? meta.at("sim_config_text") : "",
                                                meta.count("sim_config_path") ? meta.at("sim_config_path") : "");
  if (static_cast<int>(plan.scenario.setpoints.size()) != std::stoi(get("setpoints_planned")))
    throw InputError(fmt::format("{}: the stored scenario now expands to {} set points, not {}: cannot resume",
                                 store.dir().string(), plan.scenario.setpoints.size(), get("setpoints_planned")));
  return plan;
}

std::string difference_from_stored(const store::RunStore& stored, const RunPlan& plan) {
  std::map<std::string, std::string> meta;
  try {
    meta = stored.all_meta();
  } catch (const std::exception& e) {
    return fmt::format("its metadata cannot be read ({})", e.what());
  }
  auto value = [&](const char* key) { return meta.count(key) ? meta.at(key) : std::string("(none)"); };
  const std::string name = value("scenario_name");
  if (value("scenario_sha256") != sha256_hex(plan.scenario.text))
    return fmt::format("it is a run of another scenario ('{}', or the same file since changed)", name);
  if (value("cage_sha256") != sha256_hex(plan.cage_text)) return "its cage configuration differs";
  if (value("mode") != (plan.sim ? "sim" : "lab")) return fmt::format("it is a {} run", value("mode"));
  if (value("seed") != std::to_string(plan.seed)) return fmt::format("its seed is {}", value("seed"));
  if (value("realtime") != (plan.realtime || !plan.sim ? "true" : "false")) return "its --realtime differs";
  if (plan.sim && value("sim_config_sha256") != sha256_hex(plan.sim_config.text))
    return "its simulation configuration differs";
  return "";
}

void write_run_metadata(store::RunStore& store, const RunPlan& plan) {
  const auto& sc = plan.scenario;
  store.set_meta("scenario_name", sc.name);
  store.set_meta("scenario_description", sc.description);
  store.set_meta("scenario_path", sc.file.string());
  store.set_meta("scenario_text", sc.text);
  store.set_meta("scenario_sha256", sha256_hex(sc.text));
  store.set_meta("cage_path", plan.cage_path);
  store.set_meta("cage_text", plan.cage_text);
  store.set_meta("cage_sha256", sha256_hex(plan.cage_text));
  store.set_meta("mode", plan.sim ? "sim" : "lab");
  store.set_meta("realtime", plan.realtime || !plan.sim ? "true" : "false");
  store.set_meta("seed", std::to_string(plan.seed));
  if (plan.sim) {
    store.set_meta("sim_config_path", plan.sim_config.file);
    store.set_meta("sim_config_text", plan.sim_config.text);
    store.set_meta("sim_config_sha256", sha256_hex(plan.sim_config.text));
    store.set_meta(store::meta_key::sim_profile, plan.sim_config.profile);
    store.set_meta(store::meta_key::sim_profile_sha256, sha256_hex(plan.sim_config.text));
  }
  store.set_meta("software_version", std::string(version_number()));
  store.set_meta("git_revision", std::string(git_revision()));
  store.set_meta("magnetic_model", sc.magnetic_model);
  store.set_meta("magnetic_model_epoch", sc.model_epoch ? fmt::format("{}", *sc.model_epoch) : "");
  store.set_meta("setpoints_planned", std::to_string(sc.setpoints.size()));
  store.set_meta("thresholds", scenarios::thresholds_json(sc));
  store.set_meta(store::meta_key::mains_hz, fmt::format("{}", sc.mains_Hz));
  store.set_meta("started_utc", now_utc());
  store.set_meta("status", "running");
}

}  // namespace hh::runner
