// SPDX-License-Identifier: MIT
#include "sensors/i2c_bus.hpp"

#include <array>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

namespace hh::sensors {

void read_registers(I2cBus& bus, std::uint8_t address, std::uint8_t first_register, std::span<std::uint8_t> out) {
  const std::array<std::uint8_t, 1> pointer{first_register};
  bus.write_read(address, pointer, out);
}

std::uint8_t read_register(I2cBus& bus, std::uint8_t address, std::uint8_t reg) {
  std::array<std::uint8_t, 1> value{};
  read_registers(bus, address, reg, value);
  return value[0];
}

void write_registers(I2cBus& bus, std::uint8_t address, std::uint8_t first_register,
                     std::span<const std::uint8_t> values) {
  std::vector<std::uint8_t> frame;
  frame.reserve(values.size() + 1);
  frame.push_back(first_register);
  frame.insert(frame.end(), values.begin(), values.end());
  bus.write(address, frame);
}

void write_register(I2cBus& bus, std::uint8_t address, std::uint8_t reg, std::uint8_t value) {
  const std::array<std::uint8_t, 2> frame{reg, value};
  bus.write(address, frame);
}

std::string format_address(std::uint8_t address) { return fmt::format("0x{:02X}", address); }

}  // namespace hh::sensors
