#include "runner/campaign_runner.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cage/cage_config.hpp"
#include "cage/current_plan.hpp"
#include "cage/sim/default_cage.hpp"
#include "common/errors.hpp"
#include "common/stop_signal.hpp"
#include "common/time_format.hpp"
#include "common/toml_config.hpp"
#include "common/version.hpp"
#include "runner/model_ambient.hpp"
#include "runner/progress.hpp"
#include "runner/rig.hpp"
#include "runner/sha256.hpp"
#include "runner/temperature_sampling.hpp"
#include "scenarios/scenario.hpp"
#include "sensors/sample_json.hpp"
#include "store/run_store.hpp"

namespace hh::runner {
namespace {

std::string now_utc() { return utc_iso8601(std::chrono::system_clock::now()); }

std::string read_file(const std::filesystem::path& file, const char* what) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open {}", file.string(), what));
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

store::Vec3 v3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// Everything a session needs, whether it starts a run or resumes one.
struct Plan {
  scenarios::Scenario scenario;
  cage::CageConfig cage;
  std::string cage_path, cage_text;
  CampaignSimConfig sim_config;
  bool sim = false;
  std::uint64_t seed = 1;
  bool realtime = false;
};

// Every commanded field checked against the cage's limits before anything is energised.
void check_feasible(const Plan& plan) {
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

Plan plan_new(const RunRequest& r) {
  Plan plan;
  plan.scenario = scenarios::load_scenario(r.scenario_file);
  plan.sim = r.sim;
  plan.seed = r.seed;
  plan.realtime = r.realtime;
  const auto cage_file = r.cage_file ? r.cage_file : plan.scenario.cage_file;
  if (cage_file) {
    plan.cage_path = cage_file->string();
    plan.cage_text = read_file(*cage_file, "cage configuration");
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

Plan plan_resume(const store::RunStore& store) {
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
  Plan plan;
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

void write_metadata(store::RunStore& store, const Plan& plan) {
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
    store.set_meta("sim_profile", plan.sim_config.profile);
    store.set_meta("sim_profile_sha256", sha256_hex(plan.sim_config.text));
  }
  store.set_meta("software_version", std::string(version_number()));
  store.set_meta("git_revision", std::string(git_revision()));
  store.set_meta("magnetic_model", sc.magnetic_model);
  store.set_meta("magnetic_model_epoch", sc.model_epoch ? fmt::format("{}", *sc.model_epoch) : "");
  store.set_meta("setpoints_planned", std::to_string(sc.setpoints.size()));
  store.set_meta("thresholds", scenarios::thresholds_json(sc));
  store.set_meta("started_utc", now_utc());
  store.set_meta("status", "running");
}

std::string severity_of(cage::EventKind k) {
  switch (k) {
    case cage::EventKind::info:
      return "info";
    case cage::EventKind::fault:
      return "error";
    default:
      return "warning";
  }
}

// Sample every sensor `n` times, evenly over `dwell_s` from now, interleaving the chips on their one bus:
// all start together, each is read as soon as it is ready.
std::vector<store::SampleRecord> sample_dwell(Rig& rig, int setpoint, int n, double dwell_s,
                                              std::vector<Eigen::Vector3d>& true_fields) {
  std::vector<store::SampleRecord> out;
  Clock& clock = rig.clock();
  const double t0 = clock.now_s(), interval = dwell_s / n;
  std::vector<sensors::Magnetometer*> chips;
  for (const auto& [name, m] : rig.sensors()) chips.push_back(m.get());
  for (int k = 0; k < n; ++k) {
    stop_signal::throw_if_requested();
    clock.sleep_s(t0 + k * interval - clock.now_s());
    for (auto* m : chips) m->start_measurement();
    std::vector<sensors::Magnetometer*> pending = chips;
    while (!pending.empty()) {
      double next = std::numeric_limits<double>::infinity();
      for (auto it = pending.begin(); it != pending.end();) {
        if ((*it)->data_ready()) {
          const sensors::Sample s = (*it)->read_result();
          store::SampleRecord r;
          r.setpoint = setpoint;
          r.sensor = std::string(sensors::sensor_name(s.sensor));
          r.t_s = s.t_s;
          for (int a = 0; a < 3; ++a)
            r.raw_counts[static_cast<std::size_t>(a)] = s.raw_counts[static_cast<std::size_t>(a)];
          r.field_uT = v3(s.field_uT);
          r.flags = s.flags.bits();
          out.push_back(r);
          if (rig.is_simulated()) true_fields.push_back(rig.true_field_uT(s.t_s));
          it = pending.erase(it);
        } else {
          next = std::min(next, (*it)->next_poll_time_s());
          ++it;
        }
      }
      if (!pending.empty()) {
        stop_signal::throw_if_requested();
        clock.sleep_s(next - clock.now_s());
      }
    }
  }
  // The dwell lasts what the scenario asked, even when the bus was quicker.
  clock.sleep_s(t0 + dwell_s - clock.now_s());
  return out;
}

}  // namespace

RunOutcome run_campaign(const RunRequest& request) {
  const auto wall_start = std::chrono::steady_clock::now();
  std::optional<store::RunStore> store;
  Plan plan;
  int session = 0;
  if (request.resume) {
    store.emplace(store::RunStore::open(*request.resume));
    plan = plan_resume(*store);
    session = std::stoi(store->meta("sessions").value_or("1"));
  } else {
    plan = plan_new(request);
  }
  check_feasible(plan);
  const auto& setpoints = plan.scenario.setpoints;

  // The cage reports its events on the runner's thread (a Cage has one owner); they are committed with the set
  // point they happened in.
  std::vector<store::EventRecord> pending_events;
  auto sink = [&](const cage::CageEvent& e) {
    pending_events.push_back({e.time_s, now_utc(), std::nullopt, severity_of(e.kind), "cage:" + e.source, e.message});
  };

  // A resumed simulated run continues its own timeline, after the last committed set point.
  double start_time_s = 0;
  if (store && store->committed_setpoints() > 0) start_time_s = store->setpoints().back().t_end_s + 1.0;

  // The rig: refusals here (sensor not on the bus, wrong chip, cage model mismatch) come before any run
  // directory exists.
  std::unique_ptr<Rig> rig;
  if (plan.sim) {
    SimOptions o{plan.sim_config, plan.seed, plan.realtime, start_time_s};
    rig = Rig::simulated(plan.cage, plan.scenario, o, sink);
  } else {
    rig = Rig::lab(plan.cage, plan.scenario, sink);
  }

  RunOutcome outcome;
  if (!store) {
    const std::filesystem::path dir = request.out_dir.value_or(
        std::filesystem::path("runs") / (utc_compact(std::chrono::system_clock::now()) + "-" + plan.scenario.name));
    store.emplace(store::RunStore::create(dir, !plan.sim));
    write_metadata(*store, plan);
    for (const auto& [name, m] : rig->sensors()) {
      store->set_meta("sensor." + name + ".description", m->description());
      store->set_meta("sensor." + name + ".settings", nlohmann::json(m->settings()).dump());
    }
    for (const auto& [key, j] : rig->truth()) store->set_truth(key, j.dump());
  } else {
    store->set_meta("status", "running");
  }
  store->set_meta("sessions", std::to_string(session + 1));
  outcome.dir = store->dir();
  outcome.setpoints_planned = static_cast<int>(setpoints.size());
  const int first = store->committed_setpoints();
  store->add_event({rig->clock().now_s(), now_utc(), std::nullopt, "info", "runner",
                    first == 0 ? fmt::format("run started: {} set points", setpoints.size())
                               : fmt::format("run resumed at set point {} of {}", first, setpoints.size())});

  stop_signal::install();
  Progress progress(static_cast<int>(setpoints.size()), first, request.progress ? stderr : nullptr);
  int done = first;
  const double campaign_start_s = rig->clock().now_s();
  double campaign_end_s = campaign_start_s;
  try {
    for (int i = first; i < static_cast<int>(setpoints.size()); ++i) {
      stop_signal::throw_if_requested();
      const auto& p = setpoints[static_cast<std::size_t>(i)];
      store::SetpointRecord rec;
      rec.index = i;
      rec.step_index = p.step_index;
      rec.step_kind = p.step_kind;
      rec.role = p.role;
      rec.coils_off = p.coils_off;
      rec.orbit_t_s = p.orbit_t_s;
      const double commanded_at = rig->clock().now_s();
      std::vector<store::ReadbackRecord> readbacks;
      if (p.coils_off) {
        rig->cage().de_energise();
        rec.commanded_uT = v3(plan.cage.ambient_uT());
        rec.settle_s = rig->clock().now_s() - commanded_at;
      } else {
        const cage::FieldResult f = rig->cage().apply_field(p.field_uT);
        // Scored against the field the coil model predicts for the currents actually set (the supplies'
        // set-point resolution is known, not an error of the sensor).
        rec.commanded_uT = v3(f.predicted_field_uT);
        rec.current_A = v3(f.currents_A);
        rec.settle_s = f.settle_time_s;
        for (const auto& a : f.axes)
          readbacks.push_back({i, a.axis, a.readback.time_s, a.current_commanded_A, a.voltage_commanded_V,
                               a.readback.voltage_out_V, a.current_readback_A,
                               std::string(cage::to_string(a.readback.regulation)),
                               std::string(cage::to_string(a.readback.protection)), a.readback.output_on});
      }
      const auto temperature_C = read_board_temperature_C(*rig);  // while the cage settles
      // The scenario's settle time counts from the command; the cage's own settling is part of it.
      rig->clock().sleep_s(commanded_at + p.settle_s - rig->clock().now_s());
      rec.utc = now_utc();
      rec.t_start_s = rig->clock().now_s();
      std::vector<Eigen::Vector3d> true_fields;
      auto samples = sample_dwell(*rig, i, p.samples, p.dwell_s, true_fields);
      stamp_temperature(samples, temperature_C);
      rec.t_end_s = rig->clock().now_s();
      std::optional<store::Vec3> truth;
      if (!true_fields.empty()) {
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        for (const auto& t : true_fields) mean += t / static_cast<double>(true_fields.size());
        truth = v3(mean);
      }
      std::vector<store::EventRecord> events;
      events.swap(pending_events);
      store->commit_setpoint(rec, samples, readbacks, events, truth);
      campaign_end_s = rec.t_end_s;
      outcome.requested_s += p.settle_s + p.dwell_s;
      done = i + 1;
      progress.update(done);
      if (request.observer.after_setpoint) request.observer.after_setpoint(done, *rig);
    }
    rig->cage().de_energise();
    outcome.status = "complete";
  } catch (const StopRequested& e) {
    outcome.status = "interrupted";
    outcome.signal = e.signal;
  } catch (const HardwareError& e) {
    outcome.status = "failed";
    outcome.failure = e.what();
  } catch (const InputError& e) {  // e.g. a sensor refusing a setting mid-run
    outcome.status = "failed";
    outcome.failure = e.what();
  }
  // Whatever happened, the coils end de-energised: the Cage's own exception paths have done so; this is the
  // belt to those braces (and the destructor of the rig is the last one).
  std::string stop_problem;
  try {
    rig->cage().de_energise();
  } catch (const std::exception& e) {
    stop_problem = e.what();
  }
  for (auto& e : pending_events) store->add_event(e);
  pending_events.clear();
  const double t = rig->clock().now_s();
  if (outcome.status == "interrupted")
    store->add_event({t, now_utc(), std::nullopt, "warning", "runner",
                      fmt::format("interrupted by signal {} after {} of {} set points; cage de-energised",
                                  outcome.signal, done, setpoints.size())});
  if (outcome.status == "failed")
    store->add_event({t, now_utc(), std::nullopt, "error", "runner", "run failed: " + outcome.failure});
  if (!stop_problem.empty())
    store->add_event({t, now_utc(), std::nullopt, "error", "runner", "final de-energise failed: " + stop_problem});
  store->set_meta("status", outcome.status);
  store->set_meta("ended_utc", now_utc());
  if (request.observer.before_teardown) request.observer.before_teardown(*rig);
  outcome.setpoints_done = done;
  outcome.campaign_s = campaign_end_s - campaign_start_s;
  outcome.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  progress.finish(
      fmt::format("{}: {} of {} set points ({})", outcome.status, done, setpoints.size(), outcome.dir.string()));
  return outcome;
}

}  // namespace hh::runner
