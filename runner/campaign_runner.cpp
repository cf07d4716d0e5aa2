// SPDX-License-Identifier: MIT
#include "runner/campaign_runner.hpp"

#include <chrono>

#include <fmt/format.h>

#include "common/errors.hpp"
#include "common/stop_signal.hpp"
#include "runner/campaign_session.hpp"
#include "runner/progress.hpp"
#include "store/sqlite_handle.hpp"

namespace hh::runner {

namespace {

// A pause asked for while the last set point ran: the coils go to zero and stay there until resume or a stop
// (which throws StopRequested, so an Abort while paused ends the run exactly as one between set points).
void hold_while_paused(const RunRequest& request, Rig& rig, int committed) {
  if (!request.control || !request.control->pause_requested()) return;
  rig.cage().de_energise();
  if (request.observer.hold) request.observer.hold(true, committed, rig);
  while (request.control->pause_requested()) {
    stop_signal::throw_if_requested();
    (void)stop_signal::wait_for_s(0.05);  // steady time, also in virtual-time simulation; wakes on a stop
  }
  stop_signal::throw_if_requested();
  if (request.observer.hold) request.observer.hold(false, committed, rig);
}

}  // namespace

store::RunStatus status_of(RunEnd end) {
  switch (end) {
    case RunEnd::complete:
    case RunEnd::already_complete:
      return store::RunStatus::complete;
    case RunEnd::signal:
    case RunEnd::sensor_fault:
      return store::RunStatus::interrupted;
    case RunEnd::hardware_failure:
    case RunEnd::store_failed:
    case RunEnd::unexpected_failure:
    case RunEnd::start_not_recorded:
      return store::RunStatus::failed;
  }
  return store::RunStatus::failed;
}

RunOutcome run_campaign(const RunRequest& request) {
  const auto wall_start = std::chrono::steady_clock::now();
  RunOutcome outcome;
  std::unique_ptr<CampaignSession> session;
  try {
    session = open_campaign(request);  // the rig, torn down (cage de-energised) when this throws
  } catch (const StartNotRecorded& e) {
    outcome.dir = e.dir;
    outcome.end = RunEnd::start_not_recorded;
    outcome.reason = e.what();
    outcome.status_recorded = false;
    outcome.dir_removed = e.dir_removed;
    outcome.resumed = e.resumed;
    return outcome;
  }
  outcome.dir = session->store->dir();
  outcome.resumed_existing = session->resumed_existing || session->already_complete;
  outcome.resumed = request.resume || outcome.resumed_existing;
  if (session->already_complete) {  // `--out DIR` holding this run, complete: nothing to run
    outcome.end = RunEnd::already_complete;
    outcome.setpoints_done = outcome.setpoints_planned = session->store->committed_setpoints();
    return outcome;
  }
  Rig& rig = *session->rig;
  const auto& setpoints = session->plan.scenario.setpoints;
  const int planned = static_cast<int>(setpoints.size());
  outcome.setpoints_planned = planned;
  stop_signal::install();
  Progress progress(planned, session->first, request.progress ? stderr : nullptr);
  session->live_warning = [&progress, &request](const std::string& message) {
    progress.warn(message);
    if (request.observer.warning) request.observer.warning(message);
  };
  session->observer = &request.observer;
  session->stop_on_sensor_fault = request.stop_on_sensor_fault;
  int done = session->first;
  const double campaign_start_s = rig.clock().now_s();
  double campaign_end_s = campaign_start_s;
  try {
    if (request.observer.started) request.observer.started(session->plan.scenario, session->first, rig);
    for (int i = session->first; i < planned; ++i) {
      hold_while_paused(request, rig, done);
      stop_signal::throw_if_requested();
      campaign_end_s = run_setpoint(*session, i);
      const auto& p = setpoints[static_cast<std::size_t>(i)];
      outcome.requested_s += p.settle_s + p.dwell_s;
      done = i + 1;
      progress.update(done);
      if (request.observer.after_setpoint) request.observer.after_setpoint(done, rig);
    }
    rig.cage().de_energise();
    outcome.end = RunEnd::complete;
  } catch (const StopRequested& e) {
    outcome.end = RunEnd::signal;
    outcome.signal = e.signal;
  } catch (const SensorFaultStop& e) {
    outcome.end = RunEnd::sensor_fault;
    outcome.reason = e.what();
    done = e.setpoint + 1;  // committed
  } catch (const HardwareError& e) {
    outcome.end = RunEnd::hardware_failure;
    outcome.reason = e.what();
  } catch (const InputError& e) {  // e.g. a sensor refusing a setting mid-run
    outcome.end = RunEnd::hardware_failure;
    outcome.reason = e.what();
  } catch (const store::StoreWriteFailed& e) {  // the set point's transaction rolled back; the cage stops below
    outcome.end = RunEnd::store_failed;
    outcome.reason = e.what();
  } catch (const std::exception& e) {
    // Anything else (a bug, memory exhausted): the run still ends here, through close_campaign's safe stop and
    // its record, not by unwinding past them with the run left `running`.
    outcome.end = RunEnd::unexpected_failure;
    outcome.reason = e.what();
  }
  outcome.setpoints_done = done;
  session->live_warning = nullptr;  // the progress display ends with this function
  const bool store_failed = outcome.end == RunEnd::store_failed;
  if (store_failed) (void)session->store->make_room();  // for the status and the failure event
  try {
    close_campaign(*session, outcome);
  } catch (const store::StoreWriteFailed&) {
    // The cage was de-energised first thing in close_campaign; only the record of the end is missing.
    outcome.status_recorded = false;
    if (!store_failed) throw;
  }
  if (request.observer.before_teardown) request.observer.before_teardown(rig);
  outcome.campaign_s = campaign_end_s - campaign_start_s;
  outcome.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  progress.finish(
      fmt::format("{}: {} of {} set points ({})", to_string(outcome.status()), done, planned, outcome.dir.string()));
  return outcome;
}

}  // namespace hh::runner
