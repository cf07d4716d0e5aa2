// SPDX-License-Identifier: MIT
#pragma once
// The operator's "everything off" after a crash (`harness cage off`): device by device and best effort, so one
// missing supply does not keep the others on. Each reachable supply is ramped down within the slew limit from
// whatever it is set to, its output switched off, then every polarity relay opened. No model check that could
// refuse to switch a supply off, no Cage: this is the path for when the owner is gone. The model register is
// read, though, and a model other than the configured one (an RD6012 under riden-rd6006) is warned about and
// its own scale used, so the current printed is the real one and the ramp keeps to the slew limit. When the
// status read fails, the output-off is written anyway (blind) before the failure is reported.
// The cage file's auxiliary channels ([auxiliary.NAME]) are switched off with the coils: a supply channel ramped
// within its own slew limit, a command channel by its safe_command.
#include <string>
#include <vector>

#include "cage/cage_config.hpp"
#include "cage/cage_event.hpp"
#include "common/clock.hpp"

namespace hh::cage {

struct ForceOffItem {
  std::string device;  // "supply x", "relay board bridge"
  bool ok = false;
  std::string detail;  // what was found and done, or the error
};

// The cage's lock (cage/cage_lock.hpp). A lock left by a dead process is simply taken: `cage off` after a crash
// works as it is. A live holder — a campaign still running, or a harness hung with the coils on — is not
// overridden by default: a CageBusy (exit 2) names it, since switching its supplies off under it would stop it
// with a misleading "front panel" fault; `even_if_held` (`cage off --force`) switches everything off all the
// same and says whose lock it ignored (a warning event).
enum class ForceOffLock { take, even_if_held };

// Never throws for a device failure (each is reported in its item); throws only for a configuration problem
// and, with ForceOffLock::take, for a live holder of the cage (CageBusy).
[[nodiscard]] std::vector<ForceOffItem> force_off(const CageConfig& config, Clock& clock, const EventSink& sink = {},
                                                  ForceOffLock lock = ForceOffLock::take);

}  // namespace hh::cage
