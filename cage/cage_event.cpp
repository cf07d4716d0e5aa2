// SPDX-License-Identifier: MIT
#include "cage/cage_event.hpp"

namespace hh::cage {

std::string_view to_string(EventKind kind) {
  switch (kind) {
    case EventKind::info:
      return "info";
    case EventKind::warning:
      return "warning";
    case EventKind::retry:
      return "retry";
    case EventKind::reconnect:
      return "reconnect";
    case EventKind::timeout:
      return "timeout";
    case EventKind::fault:
      return "fault";
  }
  return "?";
}

}  // namespace hh::cage
