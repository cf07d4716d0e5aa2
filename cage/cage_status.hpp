// SPDX-License-Identifier: MIT
#pragma once
// The cage as it is (`harness cage status`): every supply's identity and read-back, every relay board's closed
// relays and each axis's polarity, device by device. A device that does not answer (or a supply that is not the
// configured model) is recorded with its error and the others are still read. Changes nothing: no write, no Cage.
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cage/cage_config.hpp"
#include "cage/cage_event.hpp"
#include "cage/power_supply.hpp"
#include "cage/relay_board.hpp"
#include "common/clock.hpp"

namespace hh::cage {

// Why a device's status is missing: the configuration does not fit the device (a supply of another model: the
// InputError kind, exit 2), or the device did not answer (HardwareError, exit 4).
enum class StatusError { none, input, hardware };

struct SupplyStatus {
  const AxisConfig* axis = nullptr;  // into the CageConfig read_status was given
  std::optional<SupplyIdentity> identity;
  std::optional<SupplyReadback> readback;
  StatusError error_kind = StatusError::none;
  std::string error;
};

struct RelayBoardStatus {
  const RelayBoardConfig* board = nullptr;                // into the CageConfig read_status was given
  std::optional<std::vector<std::size_t>> closed_relays;  // 0-based; absent when the board did not answer
  // Axis name and state, the axes on this board; absent when a polarity read failed (closed_relays may be there).
  std::optional<std::vector<std::pair<std::string, PolarityState>>> polarity;
  std::string error;  // a HardwareError's text ("": read)
};

struct CageStatus {
  std::vector<SupplyStatus> supplies;  // in the configuration's axis order
  std::vector<RelayBoardStatus> relay_boards;
  // Throws the first input error of a supply as InputError, else the first hardware error as HardwareError;
  // returns when every device answered.
  void throw_first_error() const;
};

// Throws only for what is not a device's answer (e.g. a bus that cannot be opened is a device failure and is
// recorded); `config` must outlive the result.
[[nodiscard]] CageStatus read_status(const CageConfig& config, Clock& clock, EventSink sink = {});

}  // namespace hh::cage
