// SPDX-License-Identifier: MIT
#include "cage/relay_board.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "common/errors.hpp"

namespace hh::cage {

std::string_view to_string(PolarityState s) {
  switch (s) {
    case PolarityState::open:
      return "open";
    case PolarityState::positive:
      return "positive";
    case PolarityState::negative:
      return "negative";
    case PolarityState::partial:
      return "partial";
    case PolarityState::shorted:
      return "both pairs closed";
  }
  return "?";
}

ModbusRelayBoard::ModbusRelayBoard(const RelayBoardConfig& config, std::shared_ptr<ModbusBus> bus)
    : label_("relay board " + config.name),
      unit_(config.endpoint.unit),
      relay_count_(config.relay_count),
      bus_(std::move(bus)) {
  bus_->set_min_query_interval(unit_, config.min_query_interval_s);
}

std::vector<bool> ModbusRelayBoard::read(int first, int count) {
  return bus_->read_coils(unit_, first, count, label_);
}

void ModbusRelayBoard::set(int relay, bool closed) { bus_->write_coil(unit_, relay, closed, label_); }

PolarityRelays::PolarityRelays(RelayBoard& board, RelayPairs pairs, std::string axis)
    : board_(board), pairs_(std::move(pairs)), axis_(std::move(axis)) {
  const std::array<int, 4> all = {pairs_.positive[0], pairs_.positive[1], pairs_.negative[0], pairs_.negative[1]};
  first_ = *std::min_element(all.begin(), all.end());
  count_ = *std::max_element(all.begin(), all.end()) - first_ + 1;
}

std::vector<bool> PolarityRelays::read_four() {
  const auto states = board_.read(first_, count_);
  auto at = [&](int relay) { return static_cast<bool>(states[static_cast<std::size_t>(relay - first_)]); };
  return {at(pairs_.positive[0]), at(pairs_.positive[1]), at(pairs_.negative[0]), at(pairs_.negative[1])};
}

PolarityState PolarityRelays::read() {
  const auto s = read_four();
  const bool pos = s[0] && s[1];
  const bool neg = s[2] && s[3];
  const bool any = s[0] || s[1] || s[2] || s[3];
  if (pos && neg) return PolarityState::shorted;
  if (pos && !s[2] && !s[3]) return PolarityState::positive;
  if (neg && !s[0] && !s[1]) return PolarityState::negative;
  return any ? PolarityState::partial : PolarityState::open;
}

void PolarityRelays::open_all() {
  for (const int relay : {pairs_.positive[0], pairs_.positive[1], pairs_.negative[0], pairs_.negative[1]})
    board_.set(relay, false);
  const PolarityState state = read();
  if (state != PolarityState::open)
    throw HardwareError(fmt::format("{}: axis {} relays read back {} after opening all four", board_.label(), axis_,
                                    to_string(state)));
}

void PolarityRelays::close_pair(int sign) {
  open_all();  // break before make, verified
  const auto& pair = sign > 0 ? pairs_.positive : pairs_.negative;
  for (const int relay : pair) board_.set(relay, true);
  const PolarityState want = sign > 0 ? PolarityState::positive : PolarityState::negative;
  const PolarityState state = read();
  if (state != want)
    throw HardwareError(fmt::format("{}: axis {} relays read back {} after closing the {} pair ({}, {})",
                                    board_.label(), axis_, to_string(state), sign > 0 ? "positive" : "negative",
                                    pair[0], pair[1]));
}

}  // namespace hh::cage
