// SPDX-License-Identifier: MIT
#pragma once
// Polarity through relays: each relay axis has an H-bridge of four relays on a Modbus relay board (Waveshare
// style: relays are coils, FC 0x01 read, FC 0x05 write; docs/hardware.md, "Modbus relay boards"). One pair closed
// gives positive current, the other negative; both pairs closed short the supply. PolarityRelays only ever closes a
// pair after reading back that all four relays are open (break before make).
#include <memory>
#include <string>
#include <vector>

#include "cage/cage_config.hpp"
#include "cage/modbus_bus.hpp"

namespace hh::cage {

// A board of numbered relays. ModbusRelayBoard drives the real one; PolarityRelays works on any (the tests
// give it a board whose relays can stick).
class RelayBoard {
 public:
  virtual ~RelayBoard() = default;
  [[nodiscard]] virtual const std::string& label() const = 0;
  [[nodiscard]] virtual std::vector<bool> read(int first, int count) = 0;  // true = closed
  virtual void set(int relay, bool closed) = 0;
};

class ModbusRelayBoard final : public RelayBoard {
 public:
  ModbusRelayBoard(const RelayBoardConfig& config, std::shared_ptr<ModbusBus> bus);
  [[nodiscard]] const std::string& label() const override { return label_; }
  [[nodiscard]] std::vector<bool> read(int first, int count) override;
  void set(int relay, bool closed) override;
  [[nodiscard]] int relay_count() const { return relay_count_; }

 private:
  std::string label_;
  int unit_;
  int relay_count_;
  std::shared_ptr<ModbusBus> bus_;
};

enum class PolarityState { open, positive, negative, partial, shorted };
[[nodiscard]] std::string_view to_string(PolarityState s);

class PolarityRelays {
 public:
  PolarityRelays(RelayBoard& board, RelayPairs pairs, std::string axis);
  [[nodiscard]] PolarityState read();
  // Opens the four relays and reads back that they are open; throws hh::HardwareError otherwise.
  void open_all();
  // sign > 0: the positive pair, < 0: the negative pair. Opens everything first (verified), then closes the
  // pair and verifies it. The caller guarantees the coil carries no current.
  void close_pair(int sign);
  [[nodiscard]] const RelayPairs& pairs() const { return pairs_; }

 private:
  std::vector<bool> read_four();
  RelayBoard& board_;
  RelayPairs pairs_;
  std::string axis_;
  int first_ = 0;
  int count_ = 0;
};

}  // namespace hh::cage
