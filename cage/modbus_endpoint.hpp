// SPDX-License-Identifier: MIT
#pragma once
// Where a Modbus unit lives: "rtu:/dev/ttyUSB0?baud=115200&slave=1" (serial line, RTU framing) or
// "tcp:127.0.0.1:1502?unit=1" (Modbus TCP, e.g. a TCP-to-RS-485 gateway). Several units may share one bus
// (one serial port, one gateway); bus_key() names the bus.
#include <string>
#include <string_view>

namespace hh::cage {

struct ModbusEndpoint {
  enum class Transport { rtu, tcp };
  Transport transport = Transport::tcp;
  // RTU
  std::string device;
  int baud = 115200;
  char parity = 'N';  // 'N', 'E' or 'O'
  int data_bits = 8;
  int stop_bits = 1;
  // TCP
  std::string host;
  std::string port;
  // Slave address (RTU) or unit identifier (TCP).
  int unit = 1;

  // The bus without the unit, e.g. "tcp:127.0.0.1:1502" or
  // "rtu:/dev/ttyUSB0?baud=115200&parity=N&data_bits=8&stop_bits=1".
  [[nodiscard]] std::string bus_key() const;
  // Canonical text of the whole endpoint (parse(text()) gives the same endpoint back).
  [[nodiscard]] std::string text() const;
  // The same bus with another unit.
  [[nodiscard]] ModbusEndpoint with_unit(int unit_id) const;
};

// Throws std::invalid_argument with the reason (the caller adds file:line and key).
[[nodiscard]] ModbusEndpoint parse_endpoint(std::string_view text);

}  // namespace hh::cage
