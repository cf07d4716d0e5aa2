// SPDX-License-Identifier: MIT
#pragma once
// Pieces the cage-related subcommands (cage, characterize, sim) share: printing cage events, reading
// vectors from the command line, the one-line form of a supply read-back.
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "cage/cage_config.hpp"
#include "cage/cage_event.hpp"
#include "cage/power_supply.hpp"

namespace hh::cli {

// Prints every cage event to stderr: "harness: [retry] tcp:127.0.0.1:1502: supply x ...".
[[nodiscard]] cage::EventSink stderr_event_sink();
// A cage configuration with a model ambient evaluated (commands that energise or simulate need the ambient;
// status and off do not, and load the file as it is).
[[nodiscard]] cage::CageConfig load_cage_with_ambient(const std::string& file);
// "10,-20,30.5" -> (10, -20, 30.5); throws hh::InputError naming `option`.
[[nodiscard]] Eigen::Vector3d parse_vector3(std::string_view text, std::string_view option);
// `characterize --out FILE`, checked before anything is energised: its directory exists and takes a new file
// (a probe file is made and removed: permissions, a read-only file system); FILE, when it exists, is a regular
// file holding a cage configuration (the one characterised, or another: never a file of another kind). The
// write itself (write_text_file_atomically) goes through FILE.tmp, so only the directory must be writable.
// hh::InputError naming the file and what is wrong.
void check_cage_output_file(const std::string& file);
// "on  12.00 V 1.234 A set, 3.95 V 1.233 A out, CC, protection none"
[[nodiscard]] std::string describe_readback(const cage::SupplyReadback& r);

}  // namespace hh::cli
