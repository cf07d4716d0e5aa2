// SPDX-License-Identifier: MIT
#pragma once
// A simulated I2C target as the simulated MCP2221A sees it: an address phase (ACK or not), then the data
// bytes of a write or a read. Register chips build on RegisterChip (register_chip.hpp).
#include <cstdint>
#include <span>

namespace hh::sensors::sim {

class I2cTarget {
 public:
  virtual ~I2cTarget() = default;
  [[nodiscard]] virtual std::uint8_t address() const = 0;
  // Address phase: true to acknowledge.
  virtual bool acknowledge_address() = 0;
  // The bytes of a write transfer after the address.
  virtual void receive(std::span<const std::uint8_t> data) = 0;
  // Fills the bytes of a read transfer.
  virtual void transmit(std::span<std::uint8_t> out) = 0;
  // True while the target holds SDA low (stuck mid-byte): nothing on the bus works.
  [[nodiscard]] virtual bool holds_sda_low() const { return false; }
};

}  // namespace hh::sensors::sim
