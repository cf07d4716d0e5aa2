// Closing a campaign session, however it ended.
#include <fmt/format.h>

#include "runner/campaign_session.hpp"

namespace hh::runner {

void close_campaign(CampaignSession& session, const RunOutcome& outcome) {
  Rig& rig = *session.rig;
  store::RunStore& store = *session.store;
  // Whatever happened, the coils end de-energised: the Cage's own exception paths have done so; this is the
  // belt to those braces (and the destructor of the rig is the last one).
  std::string stop_problem;
  try {
    rig.cage().de_energise();
  } catch (const std::exception& e) {
    stop_problem = e.what();
  }
  for (auto& e : session.pending_events) store.add_event(e);
  session.pending_events.clear();
  const double t = rig.clock().now_s();
  if (outcome.status == store::RunStatus::interrupted)
    store.add_event({t, now_utc(), std::nullopt, "warning", "runner",
                     fmt::format("interrupted by {} after {} of {} set points; cage de-energised",
                                 outcome.stopped_by.empty() ? fmt::format("signal {}", outcome.signal)
                                                            : outcome.stopped_by + " (--stop-on-sensor-fault)",
                                 outcome.setpoints_done, outcome.setpoints_planned)});
  if (outcome.status == store::RunStatus::failed)
    store.add_event({t, now_utc(), std::nullopt, "error", "runner", "run failed: " + outcome.failure});
  if (!stop_problem.empty())
    store.add_event({t, now_utc(), std::nullopt, "error", "runner", "final de-energise failed: " + stop_problem});
  store.set_meta("status", store::to_string(outcome.status));
  store.set_meta("ended_utc", now_utc());
}

}  // namespace hh::runner
