// SPDX-License-Identifier: MIT
#pragma once
// The last step of both characterisations (`harness characterize` with a magnetometer or a scalar reference):
// the updated cage configuration written to --out, or without --out its [coil] and [uncertainty] tables printed.
#include <string>

namespace hh::cli {

// `text`: the whole updated configuration. Returns the exit code (ok); a write failure throws.
int emit_characterized_config(const std::string& text, const std::string& out);

}  // namespace hh::cli
