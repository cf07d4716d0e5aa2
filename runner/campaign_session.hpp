// SPDX-License-Identifier: MIT
#pragma once
// The pieces of run_campaign: the plan of a session (a new run or a resumed one), opening the session (rig,
// run directory, metadata), one set point, and closing (the last de-energise, the final events and status).
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cage/cage_config.hpp"
#include "cage/cage_event.hpp"
#include "runner/campaign_reference.hpp"
#include "runner/campaign_runner.hpp"
#include "runner/campaign_sim_config.hpp"
#include "runner/rig.hpp"
#include "runner/run_lock.hpp"
#include "scenarios/scenario.hpp"
#include "store/run_store.hpp"

namespace hh::runner {

// Everything a session needs, whether it starts a run or resumes one.
struct RunPlan {
  scenarios::Scenario scenario;
  cage::CageConfig cage;
  std::string cage_path, cage_text;
  CampaignSimConfig sim_config;
  bool sim = false;
  std::uint64_t seed = 1;
  bool realtime = false;
};

// A new run from the request's scenario, cage and simulation config (hh::InputError for any of them).
[[nodiscard]] RunPlan plan_new_run(const RunRequest& request);
// The run as its store recorded it (hh::InputError when complete, or when the record does not add up).
[[nodiscard]] RunPlan plan_resumed_run(const store::RunStore& store);
// Every commanded field checked against the cage's limits before anything is energised.
void check_feasible(const RunPlan& plan);
// The run's metadata: inputs with their hashes, mode, software, model, thresholds; status "running".
void write_run_metadata(store::RunStore& store, const RunPlan& plan);

[[nodiscard]] std::string now_utc();

// The store failed (disk full, a file-size limit) while the start of a session was recorded: run_campaign
// turns it into a failed outcome with start_recorded false.
struct StartNotRecorded : std::runtime_error {
  StartNotRecorded(const std::string& what, std::filesystem::path run_dir, bool resumed_run, bool removed)
      : std::runtime_error(what), dir(std::move(run_dir)), resumed(resumed_run), dir_removed(removed) {}
  std::filesystem::path dir;
  bool resumed;      // the session continued a run: what it had is kept
  bool dir_removed;  // a new run: DIR was created by it and is gone again
};

// `run --out DIR` where DIR holds a run: empty when that run is this one (same scenario, cage, mode, seed,
// simulation configuration and timing), else what differs. Throws nothing; a key missing differs.
[[nodiscard]] std::string difference_from_stored(const store::RunStore& stored, const RunPlan& plan);

// `harness run --stop-on-sensor-fault`: thrown after the set point with the first flagged sample is committed;
// the run ends interrupted (resumable), the cage de-energised.
struct SensorFaultStop : std::runtime_error {
  explicit SensorFaultStop(int setpoint_index)
      : std::runtime_error("a sensor fault at set point " + std::to_string(setpoint_index)),
        setpoint(setpoint_index) {}
  int setpoint;
};

// One session of a campaign, from opening to closing. Not movable: the rig's event sink points into it.
struct CampaignSession {
  RunLock lock;  // one process per run directory; declared first, so released after the store closes
  RunPlan plan;
  std::optional<store::RunStore> store;
  // The cage reports its events on the runner's thread (a Cage has one owner); they are committed with the
  // set point they happened in.
  std::vector<store::EventRecord> pending_events;
  std::unique_ptr<Rig> rig;
  std::unique_ptr<CampaignReference> reference;  // [campaign.reference]; after the rig, so destroyed before it
  int first = 0;  // the first set point of this session (after those already committed)
  // `run --out DIR` where DIR holds this very run: resumed, or (complete) nothing to run and no rig built.
  bool resumed_existing = false;
  bool already_complete = false;
  // Live warnings (printed above the progress bar as they happen); set by run_campaign.
  std::function<void(const std::string&)> live_warning;
  const RunObserver* observer = nullptr;                    // the request's, for set points as they commit
  bool stop_on_sensor_fault = false;                        // the first flagged sample ends the run, interrupted
  std::vector<double> recent_retries_s;                     // Clock times of the Modbus retries of the last 10 s
  double retry_storm_warned_s = -1e300;                     // when the last retry-storm warning was given
  std::map<std::string, Eigen::Vector3d> first_ambient_uT;  // each sensor's mean at the first ambient check

  CampaignSession() = default;
  CampaignSession(const CampaignSession&) = delete;
  CampaignSession& operator=(const CampaignSession&) = delete;
};

// Plans the session, checks it, builds the rig, then creates (or reopens) the run directory and records the
// start. Every refusal (hh::InputError) comes before a new run directory exists.
[[nodiscard]] std::unique_ptr<CampaignSession> open_campaign(const RunRequest& request);

// Set point `index`: command the cage (or switch it off), settle, sample every sensor for the dwell, commit
// it with its readbacks, events and (simulated) true field. Returns the Clock time the dwell ended. The stop
// signal and hardware failures propagate as exceptions.
double run_setpoint(CampaignSession& session, int index);

// Whatever ended the session (outcome.status), the coils end de-energised; pending events, a last event
// saying why the run stopped, the status and the end time go to the store.
void close_campaign(CampaignSession& session, const RunOutcome& outcome);

}  // namespace hh::runner
