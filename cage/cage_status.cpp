// SPDX-License-Identifier: MIT
#include "cage/cage_status.hpp"

#include "cage/modbus_bus.hpp"
#include "cage/modbus_supply.hpp"
#include "common/errors.hpp"

namespace hh::cage {

void CageStatus::throw_first_error() const {
  for (const auto& s : supplies)
    if (s.error_kind == StatusError::input) throw InputError(s.error);
  for (const auto& s : supplies)
    if (s.error_kind == StatusError::hardware) throw HardwareError(s.error);
  for (const auto& b : relay_boards)
    if (!b.error.empty()) throw HardwareError(b.error);
}

CageStatus read_status(const CageConfig& config, Clock& clock, EventSink sink) {
  ModbusBusPool pool(config.bus, clock, std::move(sink));
  CageStatus status;
  for (const auto& axis : config.axes) {
    SupplyStatus s;
    s.axis = &axis;
    ModbusSupply supply(axis, pool.bus(axis.endpoint), clock);
    try {
      s.identity = supply.identify();
      s.readback = supply.read();
    } catch (const InputError& e) {
      s.error_kind = StatusError::input;
      s.error = e.what();
    } catch (const HardwareError& e) {
      s.error_kind = StatusError::hardware;
      s.error = e.what();
    }
    status.supplies.push_back(std::move(s));
  }
  for (const auto& board_config : config.relay_boards) {
    RelayBoardStatus b;
    b.board = &board_config;
    try {
      ModbusRelayBoard board(board_config, pool.bus(board_config.endpoint));
      const auto states = board.read(0, board_config.relay_count);
      std::vector<std::size_t> closed;
      for (std::size_t r = 0; r < states.size(); ++r)
        if (states[r]) closed.push_back(r);
      b.closed_relays = std::move(closed);
      std::vector<std::pair<std::string, PolarityState>> polarity;
      for (const auto& axis : config.axes) {
        if (!axis.relays || axis.relays->board != board_config.name) continue;
        PolarityRelays relays(board, *axis.relays, axis.name);
        polarity.emplace_back(axis.name, relays.read());
      }
      b.polarity = std::move(polarity);
    } catch (const HardwareError& e) {
      b.error = e.what();
    }
    status.relay_boards.push_back(std::move(b));
  }
  return status;
}

}  // namespace hh::cage
