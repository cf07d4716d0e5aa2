// SPDX-License-Identifier: MIT
// Opening a campaign session: plan, feasibility, rig, then the run directory and the record of the start.
#include <algorithm>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "common/diagnostic_output.hpp"
#include "common/errors.hpp"
#include "common/time_format.hpp"
#include "runner/campaign_session.hpp"
#include "sensors/sample_json.hpp"
#include "store/sqlite_handle.hpp"

namespace hh::runner {
namespace {

Severity severity_of(cage::EventKind k) {
  switch (k) {
    case cage::EventKind::info:
      return Severity::info;
    case cage::EventKind::fault:
      return Severity::error;
    default:
      return Severity::warning;
  }
}

// What the rig identified itself as, by run_meta key: each sensor (chip, address, bus) and the bus it is on (the
// bridge and its serial), and the supplies that drove the coils (model, serial, firmware). The report's provenance
// names them.
std::vector<std::pair<std::string, std::string>> rig_identity(const CampaignSession& s) {
  std::vector<std::pair<std::string, std::string>> id;
  for (const auto& [name, m] : s.rig->sensors()) {
    id.emplace_back(store::meta_key::sensor_description(name), m->description());
    id.emplace_back(store::meta_key::sensor_bridge(name), s.rig->bus_description());
  }
  if (s.rig->has_cage()) {
    nlohmann::json supplies = nlohmann::json::array();
    const auto& ids = s.rig->cage().identities();
    for (std::size_t i = 0; i < ids.size(); ++i)
      supplies.push_back({{"axis", s.rig->cage().config().axes[i].name},
                          {"name", s.rig->cage().config().axes[i].profile.name},
                          {"model", ids[i].model},
                          {"model_code", ids[i].model_code},
                          {"detail", ids[i].detail}});
    id.emplace_back(store::meta_key::supplies, supplies.dump());
  }
  return id;
}

// A resumed session on other hardware (a supply or a bridge swapped between sessions) mixes two instruments
// in one run: the record keeps the first session's identity and says, as a warning, what differs now.
void record_identity_changes(CampaignSession& s, int session) {
  for (const auto& [key, now] : rig_identity(s)) {
    const std::optional<std::string> before = s.store->meta(key);
    if (before == now) continue;
    // A run begun before the bridge was recorded apart names it in the sensor's description, compared above.
    if (!before && key.ends_with(store::meta_key::sensor_bridge(""))) continue;
    s.pending_events.push_back(
        {s.rig->clock().now_s(), now_utc(), std::nullopt, Severity::warning, "runner",
         fmt::format("session {} runs on other hardware than the run began with: {} is {} (recorded: {})", session,
                     key, now, before.value_or("nothing"))});
  }
}

// The sessions a resumed run has had (run_meta "sessions", 1 when absent).
int stored_sessions(const store::RunStore& store) {
  return std::stoi(store.meta(store::meta_key::sessions).value_or("1"));
}

// Everything a session records before its first set point: a new run's metadata (or a resumed run's status),
// the rig's start-up events and the start event.
void record_start(CampaignSession& s, const std::filesystem::path& new_dir, int sessions) {
  const RunPlan& plan = s.plan;
  if (!s.store) {
    s.store.emplace(store::RunStore::create(new_dir, !plan.sim));
    s.lock.acquire(s.store->dir());
    write_run_metadata(*s.store, plan);
    for (const auto& [key, value] : rig_identity(s)) s.store->set_meta(key, value);
    for (const auto& [name, m] : s.rig->sensors())
      s.store->set_meta(store::meta_key::sensor_settings(name), nlohmann::json(m->settings()).dump());
    s.store->set_truth(s.rig->truth());
    if (s.reference) {
      namespace key = store::meta_key;
      s.store->set_meta(key::reference_connection, s.reference->connection);
      s.store->set_meta(key::reference_name, s.reference->instrument->name());
      s.store->set_meta(key::reference_stated_sigma_uT,
                        fmt::format("{}", s.reference->instrument->stated_sigma_uT()));
      s.store->set_meta(key::reference_scale_sigma, fmt::format("{}", s.reference->plan.scale_sigma));
      s.store->set_meta(key::reference_readings, std::to_string(s.reference->plan.readings));
    }
  } else {
    s.store->set_meta(store::meta_key::status, to_string(RunStatus::running));
    record_identity_changes(s, sessions + 1);
  }
  s.store->set_meta(store::meta_key::sessions, std::to_string(sessions + 1));
  s.first = s.store->committed_setpoints();
  const std::size_t planned = plan.scenario.setpoints.size();
  // The rig's start-up events (the cage taken to a known state) happened before this one: stored first, so the
  // events table is in time order.
  for (const auto& e : s.pending_events) s.store->add_event(e);
  s.pending_events.clear();
  s.store->add_event({s.rig->clock().now_s(), now_utc(), std::nullopt, Severity::info, "runner",
                      s.first == 0 ? fmt::format("run started: {} set points", planned)
                                   : fmt::format("run resumed at set point {} of {}", s.first, planned)});
}

}  // namespace

std::unique_ptr<CampaignSession> open_campaign(const RunRequest& request) {
  auto session = std::make_unique<CampaignSession>();
  CampaignSession& s = *session;
  int sessions = 0;
  if (request.resume) {
    s.lock.acquire(*request.resume);
    s.store.emplace(store::RunStore::open(*request.resume));
    s.plan = plan_resumed_run(*s.store);
    sessions = stored_sessions(*s.store);
  } else {
    s.plan = plan_new_run(request);
    // `--out DIR` holding a run: this run's own (same scenario text, cage, mode, seed, simulation) is resumed,
    // or left as it is when complete; any other run is refused and never written to.
    if (request.out_dir && std::filesystem::exists(*request.out_dir / "run.sqlite")) {
      const std::filesystem::path& dir = *request.out_dir;
      std::string status;
      {
        const store::RunStore stored = store::RunStore::open(dir, true);
        if (const std::string diff = difference_from_stored(stored, s.plan); !diff.empty())
          throw InputError(
              fmt::format("{}: already holds a run, and {}; it is left as it is: choose another --out "
                          "(or continue that run with harness run --resume {})",
                          dir.string(), diff, dir.string()));
        status = stored.meta(store::meta_key::status).value_or("");
      }
      s.lock.acquire(dir);
      if (parse_run_status(status) == RunStatus::complete) {
        s.store.emplace(store::RunStore::open(dir, true));
        s.already_complete = true;
        return session;
      }
      s.store.emplace(store::RunStore::open(dir));
      s.plan = plan_resumed_run(*s.store);
      sessions = stored_sessions(*s.store);
      s.resumed_existing = true;
    }
  }
  const std::filesystem::path new_dir = request.out_dir.value_or(
      std::filesystem::path("runs") / (utc_compact(std::chrono::system_clock::now()) + "-" + s.plan.scenario.name));
  if (!s.store) store::RunStore::check_new_run_dir(new_dir);  // before any hardware is touched
  check_feasible(s.plan);
  const RunPlan& plan = s.plan;
  if (plan.scenario.reference) (void)campaign_reference_spec(*plan.scenario.reference, plan.sim);

  auto sink = [&s](const cage::CageEvent& e) {
    s.pending_events.push_back(
        {e.time_s, now_utc(), std::nullopt, severity_of(e.kind), "cage:" + e.source, e.message});
    if (!s.live_warning) return;
    if (e.kind == cage::EventKind::warning || e.kind == cage::EventKind::timeout ||
        (e.kind == cage::EventKind::fault && !e.thrown)) {
      s.live_warning(e.source + ": " + e.message);
    } else if (e.kind == cage::EventKind::retry) {
      // One retry is routine on a cheap supply's bus; five within 10 s is a storm worth saying at once.
      auto& r = s.recent_retries_s;
      r.push_back(e.time_s);
      r.erase(r.begin(), std::find_if(r.begin(), r.end(), [&](double t) { return t >= e.time_s - 10.0; }));
      if (r.size() >= 5 && e.time_s - s.retry_storm_warned_s > 10.0) {
        s.retry_storm_warned_s = e.time_s;
        s.live_warning(fmt::format("bus retry storm: {} Modbus retries in 10 s (last: {})", r.size(), e.message));
      }
    }
  };

  // A resumed simulated run continues its own timeline, after the last committed set point.
  double start_time_s = 0;
  if (s.store && s.store->committed_setpoints() > 0) start_time_s = s.store->setpoints().back().t_end_s + 1.0;

  // The rig: refusals here (sensor not on the bus, wrong chip, cage model mismatch) come before any run
  // directory exists.
  const RigSpec spec = rig_spec_from_scenario(plan.scenario, plan.cage);
  if (plan.sim) {
    SimOptions o{plan.sim_config, plan.seed, plan.realtime, start_time_s};
    s.rig = Rig::simulated(spec, o, sink);
  } else {
    s.rig = Rig::lab(spec, sink);
  }

  // The rate each chip can give at its settings, as `harness sensors read` checks it: asked for more, a dwell
  // would hold fewer samples than planned.
  for (const auto& [name, m] : s.rig->sensors())
    if (plan.scenario.sample_rate_Hz > m->max_rate_hz())
      throw InputError(fmt::format("{}: sample_rate_Hz = {:g} exceeds the {}'s maximum of {:.1f} Hz at its settings",
                                   plan.scenario.file.string(), plan.scenario.sample_rate_Hz, name,
                                   m->max_rate_hz()));
  if (request.progress)
    diag::print(
        stderr, "harness run: {} set points, planned {:.1f} min of settle and dwell (plus ramps and bus)\n",
        plan.scenario.setpoints.size() - static_cast<std::size_t>(s.store ? s.store->committed_setpoints() : 0),
        plan.scenario.planned_s() / 60);

  // The scalar reference, opened before any run directory exists (a bad spec or a port in use is refused first).
  if (plan.scenario.reference)
    s.reference =
        open_campaign_reference(*plan.scenario.reference, plan.sim, plan.seed, *s.rig, request.make_reference);

  // The record of the start. The store failing here (disk full, a file-size limit) ends the session before
  // the campaign's first command: a new run has recorded nothing and its run.sqlite is removed again (a
  // half-written one could be neither resumed nor reported); a resumed run keeps what it had.
  const bool resumed = s.store.has_value();
  const bool dir_existed = std::filesystem::exists(new_dir);
  const std::string status_before =
      resumed ? s.store->meta(store::meta_key::status).value_or(to_string(RunStatus::interrupted)) : "";
  try {
    record_start(s, new_dir, sessions);
  } catch (const store::StoreWriteFailed& e) {
    bool removed = false;
    if (resumed) {
      (void)s.store->make_room();
      try {
        s.store->set_meta(store::meta_key::status, status_before);  // "running" may have been written; it is not
      } catch (const std::exception&) {
      }
    } else {
      s.store.reset();
      std::error_code ec;
      for (const char* suffix : {"", "-wal", "-shm", "-journal"})
        std::filesystem::remove(new_dir / (std::string("run.sqlite") + suffix), ec);
      if (!dir_existed) removed = std::filesystem::remove(new_dir, ec);
    }
    throw StartNotRecorded(e.what(), resumed ? s.store->dir() : new_dir, resumed, removed);
  }
  return session;
}

}  // namespace hh::runner
