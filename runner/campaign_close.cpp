// SPDX-License-Identifier: MIT
// Closing a campaign session, however it ended.
#include <fmt/format.h>

#include "runner/campaign_session.hpp"

namespace hh::runner {

void close_campaign(CampaignSession& session, const RunOutcome& outcome) {
  Rig& rig = *session.rig;
  store::RunStore& store = *session.store;
  // Whatever happened, the coils end de-energised: the Cage's own exception paths have done so; this is the
  // belt to those braces (and the destructor of the rig is the last one).
  // A run stopped between two set points left the last one's field on: that stop is a safe stop, recorded with
  // its cause and (below) the set point it kept from running.
  std::string stop_problem;
  try {
    if (outcome.status() == store::RunStatus::complete || !rig.cage().may_be_energised())
      rig.cage().de_energise();
    else if (outcome.end == RunEnd::signal)
      rig.cage().de_energise(fmt::format("stop requested by signal {}", outcome.signal));
    else if (outcome.end == RunEnd::sensor_fault)
      rig.cage().de_energise("stop requested: " + outcome.reason);
    else
      rig.cage().de_energise("run failed");
  } catch (const std::exception& e) {
    stop_problem = e.what();
  }
  // The status first: on a full disk the few bytes it needs may still fit where the events do not.
  const store::RunStatus status = outcome.status();
  store.set_meta(store::meta_key::status, to_string(status));
  store.set_meta(store::meta_key::ended_utc, now_utc());
  // A run that stopped early stopped inside set point `setpoints_done` (the next one): the events of that set
  // point, and the stop itself, carry its number.
  std::optional<int> stopped_in;
  if (status != store::RunStatus::complete && outcome.setpoints_done < outcome.setpoints_planned)
    stopped_in = outcome.setpoints_done;
  for (auto& e : session.pending_events) {
    if (!e.setpoint) e.setpoint = stopped_in;
    store.add_event(e);
  }
  session.pending_events.clear();
  const double t = rig.clock().now_s();
  if (status == store::RunStatus::interrupted)
    store.add_event({t, now_utc(), stopped_in, Severity::warning, "runner",
                     fmt::format("interrupted by {} after {} of {} set points; cage de-energised",
                                 outcome.end == RunEnd::signal ? fmt::format("signal {}", outcome.signal)
                                                               : outcome.reason + " (--stop-on-sensor-fault)",
                                 outcome.setpoints_done, outcome.setpoints_planned)});
  if (status == store::RunStatus::failed)
    store.add_event({t, now_utc(), stopped_in, Severity::error, "runner", "run failed: " + outcome.reason});
  if (!stop_problem.empty())
    store.add_event(
        {t, now_utc(), std::nullopt, Severity::error, "runner", "final de-energise failed: " + stop_problem});
}

}  // namespace hh::runner
