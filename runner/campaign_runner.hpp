// SPDX-License-Identifier: MIT
#pragma once
// The campaign runner: per set point, command the cage → settle → sample every sensor for the dwell
// (interleaved on their one bus) → commit to the run store. Everything is checked before anything is
// energised; SIGINT/SIGTERM stops safely (cage de-energised, run marked interrupted, all committed set
// points kept); `resume` continues after the last committed set point.
#include <atomic>
#include <csignal>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/stop_signal.hpp"
#include "scenarios/scenario.hpp"
#include "sensors/scalar_reference.hpp"
#include "store/records.hpp"
#include "store/vocabulary.hpp"

namespace hh::runner {

class Rig;

// One committed set point as it went to the store (for a live view): valid during the call only.
struct CommittedSetpoint {
  const store::SetpointRecord& setpoint;
  const std::vector<store::SampleRecord>& samples;
  const std::vector<store::ReadbackRecord>& readbacks;  // empty for coils-off set points
};

// For tests and tools that watch a run in-process (the live view). Every callback runs on the runner's thread,
// between the steps of the campaign, so it must return quickly: it may hand data on, never wait for a reader.
struct RunObserver {
  // Once, after the rig is built and before the first set point of this session (`first` already committed).
  std::function<void(const scenarios::Scenario& scenario, int first, Rig& rig)> started;
  // After each committed set point.
  std::function<void(const CommittedSetpoint& committed)> setpoint_committed;
  std::function<void(int committed, Rig& rig)> after_setpoint;
  // A live warning (flagged samples, an ambient drift, a retry storm), as printed above the progress bar.
  std::function<void(const std::string& message)> warning;
  // Pause: `holding` true once the coils are de-energised and the run holds (after `committed` set points);
  // false when it resumes.
  std::function<void(bool holding, int committed, Rig& rig)> hold;
  // Once after the final de-energise, before the rig is torn down.
  std::function<void(Rig& rig)> before_teardown;
};

// Pause / Resume / Abort from another thread (the live view's buttons). The runner polls it between set
// points: a pause lets the current set point finish, then holds the coils at zero until resume() (or a
// stop). abort() is the stop of SIGINT itself (common/stop_signal): the run ends interrupted, resumable.
class RunControl {
 public:
  void pause() { pause_.store(true); }
  void resume() { pause_.store(false); }
  static void abort() { stop_signal::request(SIGINT); }
  [[nodiscard]] bool pause_requested() const { return pause_.load(); }

 private:
  std::atomic<bool> pause_{false};
};

// Builds the campaign's scalar reference from its parsed spec (and, in simulation, the true field at the moment
// of a reading). Tests replace the instrument with one that fails on cue; empty: sensors::make_scalar_reference.
using ReferenceFactory = std::function<std::unique_ptr<sensors::ScalarReference>(
    const sensors::ScalarReferenceSpec& spec, const std::function<Eigen::Vector3d()>& true_field_uT)>;

struct RunRequest {
  std::filesystem::path scenario_file;          // a new run...
  std::optional<std::filesystem::path> resume;  // ...or continue this run directory
  bool sim = false;
  std::optional<std::filesystem::path> sim_config;
  std::optional<std::string> sim_profile;  // with sim and no sim_config: a compiled-in profile (default realistic)
  std::optional<std::filesystem::path> cage_file;  // overrides the scenario's [campaign] cage
  std::optional<std::filesystem::path> out_dir;    // default runs/<UTC>-<scenario name>/
  std::uint64_t seed = 1;
  bool realtime = false;
  bool progress = true;
  bool stop_on_sensor_fault = false;  // the first flagged sample (saturated, stale, frozen) ends the run, interrupted
  RunObserver observer;
  RunControl* control = nullptr;    // Pause/Resume/Abort (the live view); null: none
  ReferenceFactory make_reference;  // tests only
};

// How a run ended. Each ending carries its own part of RunOutcome's payload (named beside it); the status
// stored in run_meta follows from it (status_of).
enum class RunEnd {
  complete,            // every set point run
  already_complete,    // a new run's --out DIR held this run, complete: nothing run again
  signal,              // interrupted by a signal: `signal`
  sensor_fault,        // interrupted at the first flagged sample (--stop-on-sensor-fault): `reason`
  hardware_failure,    // failed: `reason`, the hardware error (or a setting a sensor refused mid-run)
  store_failed,        // failed: run.sqlite could not be written mid-run (disk full, a file-size limit,
                       // an I/O error): `reason`; `status_recorded`
  unexpected_failure,  // failed on an error that is neither the hardware's, the input's nor the store's (a bug,
                       // memory exhausted): still through the safe stop and recorded, resumable; `reason`
  start_not_recorded,  // failed: the store failed while the start of the session was being recorded:
                       // `reason`; `dir_removed`
};

// complete for complete and already_complete, interrupted for signal and sensor_fault, failed for the rest.
[[nodiscard]] store::RunStatus status_of(RunEnd end);

struct RunOutcome {
  std::filesystem::path dir;
  RunEnd end = RunEnd::complete;
  int setpoints_done = 0;
  int setpoints_planned = 0;
  int signal = 0;      // RunEnd::signal: the signal
  std::string reason;  // sensor_fault: the flagged sample; the failures: why
  // store_failed: false when even the status and the failure event did not fit (they need only a few bytes).
  bool status_recorded = true;
  // start_not_recorded: a new run then recorded nothing (its run.sqlite is removed, and DIR too when this run
  // created it: dir_removed); a resumed run keeps every set point it had. Nothing was energised: the rig is torn
  // down before the campaign's first command.
  bool dir_removed = false;
  // A new run's --out DIR held this run (same scenario text, cage, mode, seed and simulation): resumed, or,
  // complete, nothing run again (RunEnd::already_complete).
  bool resumed_existing = false;
  bool resumed = false;    // this session continued a run (--resume, or resumed_existing)
  double wall_s = 0;       // this session's wall-clock time, start-up and safe stop included
  double campaign_s = 0;   // Clock time from the first set point's command to the end of the last dwell
  double requested_s = 0;  // this session's Σ(settle + dwell) asked for by the scenario

  [[nodiscard]] store::RunStatus status() const { return status_of(end); }
};

// Throws hh::InputError (nothing energised, no run directory created) for a bad scenario, cage or
// simulation config, a set point outside the cage's limits (naming the step's file:line, the axis and the
// current), a sensor the rig does not have, or a run that cannot be resumed. Hardware failures and signals
// during the run do not throw: they end the run with status failed / interrupted.
[[nodiscard]] RunOutcome run_campaign(const RunRequest& request);

}  // namespace hh::runner
