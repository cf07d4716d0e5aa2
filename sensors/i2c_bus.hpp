// SPDX-License-Identifier: MIT
#pragma once
// An I2C master seen from a sensor driver: write, read, and write-then-read with a repeated start. Every
// implementation (MCP2221A over HID, Linux i2c-dev, a simulated bridge) maps its failures onto I2cError so
// drivers and the CLI report them the same way.
#include <cstdint>
#include <span>
#include <string>

#include "common/errors.hpp"

namespace hh::sensors {

// A bus failure (exit 4 through hh::HardwareError). `kind` lets callers tell a missing chip from a broken bus.
struct I2cError : HardwareError {
  enum class Kind {
    nack,       // the target did not acknowledge its address or a data byte
    timeout,    // the transfer did not complete within the bus timeout
    bus_stuck,  // SCL or SDA held low: the bus is unusable until the target is power-cycled
    transport,  // the bridge itself failed (USB, ioctl, protocol desynchronised)
  };
  I2cError(Kind error_kind, std::uint8_t target_address, const std::string& message)
      : HardwareError(message), kind(error_kind), address(target_address) {}
  Kind kind;
  std::uint8_t address;  // 7-bit address of the transfer, or 0 when not transfer-specific
};

class I2cBus {
 public:
  virtual ~I2cBus() = default;

  // START, address+W, data, STOP. `data` must hold at least one byte.
  virtual void write(std::uint8_t address, std::span<const std::uint8_t> data) = 0;
  // START, address+R, data, STOP. `data.size()` >= 1 bytes are read.
  virtual void read(std::uint8_t address, std::span<std::uint8_t> data) = 0;
  // START, address+W, tx, repeated START, address+R, rx, STOP: the usual register read.
  virtual void write_read(std::uint8_t address, std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) = 0;

  // For messages, e.g. "MCP2221A SN 0001234567 (/dev/hidraw3)" or "/dev/i2c-1".
  [[nodiscard]] virtual std::string description() const = 0;

  // How long one transfer may take before it fails with Kind::timeout.
  [[nodiscard]] double timeout_s() const { return timeout_s_; }
  virtual void set_timeout_s(double timeout_s) { timeout_s_ = timeout_s; }

 protected:
  double timeout_s_ = 0.1;
};

// Register access for chips with an auto-incrementing register pointer (both magnetometers).
void read_registers(I2cBus& bus, std::uint8_t address, std::uint8_t first_register, std::span<std::uint8_t> out);
[[nodiscard]] std::uint8_t read_register(I2cBus& bus, std::uint8_t address, std::uint8_t reg);
void write_registers(I2cBus& bus, std::uint8_t address, std::uint8_t first_register,
                     std::span<const std::uint8_t> values);
void write_register(I2cBus& bus, std::uint8_t address, std::uint8_t reg, std::uint8_t value);

// A 7-bit address as written in messages: "0x20".
[[nodiscard]] std::string format_address(std::uint8_t address);

}  // namespace hh::sensors
