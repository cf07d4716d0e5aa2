// SPDX-License-Identifier: MIT
#pragma once
// The cage as the run was told it (run_meta "cage_text"), read by cage/'s own parser (cage::parse_cage_config:
// every key checked, malformed values refused with the file, line and key): the configured coil matrix, the
// supplies' current steps and polarity method, and the cage's stated uncertainty (the optional `[uncertainty]`
// table, cage::CageUncertainty; its keys in docs/cage-uncertainty.md).
#include <array>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "analysis/run_record.hpp"
#include "cage/cage_uncertainty.hpp"
#include "metrology/budget.hpp"
#include "metrology/currents.hpp"

namespace hh::analysis {

struct StatedCage {
  Eigen::Matrix3d coil_uT_per_A = Eigen::Matrix3d::Identity();
  std::array<metrology::SupplyAxis, 3> supplies{};   // steps of the set point and read-back registers
  bool offset_follows_polarity = false;              // polarity relays: the supply's offset flips with the sign
  std::optional<cage::CageUncertainty> uncertainty;  // the [uncertainty] table, parsed by cage/
};

// std::nullopt when the run recorded no cage text.
[[nodiscard]] std::optional<StatedCage> stated_cage(const RunRecord& run);
// The same from a cage file's text (`harness plan`, before any run exists); `file` names it in errors.
[[nodiscard]] std::optional<StatedCage> stated_cage_of_text(const std::string& text, const std::string& file);

}  // namespace hh::analysis
