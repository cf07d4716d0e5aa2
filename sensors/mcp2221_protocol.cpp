// SPDX-License-Identifier: MIT
#include "sensors/mcp2221_protocol.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace hh::sensors::mcp2221 {

std::uint8_t speed_divider(int scl_hz) {
  // The divider is one byte: 12 MHz / 258 ≈ 46.5 kHz is the slowest; the chip is specified to 400 kHz.
  if (scl_hz < 47000 || scl_hz > 400000)
    throw std::invalid_argument(fmt::format("MCP2221A I2C speed {} Hz is outside 47–400 kHz", scl_hz));
  return static_cast<std::uint8_t>(std::lround(i2c_reference_clock_hz / scl_hz) - 3);
}

double speed_hz(std::uint8_t divider) { return i2c_reference_clock_hz / (divider + 3.0); }

namespace {
// Bytes 0–3 of every I2C command: code, length (LE), address byte.
HidReport i2c_header(std::uint8_t command, std::uint16_t length, std::uint8_t address_byte) {
  HidReport r{};
  r[0] = command;
  r[1] = static_cast<std::uint8_t>(length & 0xFF);
  r[2] = static_cast<std::uint8_t>(length >> 8);
  r[3] = address_byte;
  return r;
}
}  // namespace

HidReport encode_status(bool cancel_transfer, std::optional<std::uint8_t> divider) {
  HidReport r{};
  r[0] = cmd_status_set_parameters;
  if (cancel_transfer) r[2] = sub_cancel_transfer;
  if (divider) {
    r[3] = sub_set_speed;
    r[4] = *divider;
  }
  return r;
}

HidReport encode_i2c_write(std::uint8_t command, std::uint8_t address, std::uint16_t total_length,
                           std::span<const std::uint8_t> chunk) {
  if (chunk.size() > max_chunk_bytes) throw std::invalid_argument("MCP2221A write chunk longer than 60 bytes");
  HidReport r = i2c_header(command, total_length, static_cast<std::uint8_t>(address << 1));
  std::copy(chunk.begin(), chunk.end(), r.begin() + 4);
  return r;
}

HidReport encode_i2c_read(std::uint8_t command, std::uint8_t address, std::uint16_t length) {
  return i2c_header(command, length, static_cast<std::uint8_t>((address << 1) | 1));
}

HidReport encode_get_i2c_data() {
  HidReport r{};
  r[0] = cmd_get_i2c_data;
  return r;
}

HidReport encode_reset_chip() {
  HidReport r{};
  r[0] = cmd_reset_chip;
  r[1] = 0xAB;
  r[2] = 0xCD;
  r[3] = 0xEF;
  return r;
}

Status decode_status(const HidReport& reply) {
  Status s;
  s.cancel_result = reply[2];
  s.speed_result = reply[3];
  s.requested_divider = reply[4];
  s.engine_state = reply[8];
  s.requested_length = static_cast<std::uint16_t>(reply[9] | (reply[10] << 8));
  s.transferred_length = static_cast<std::uint16_t>(reply[11] | (reply[12] << 8));
  s.buffer_counter = reply[13];
  s.divider = reply[14];
  s.i2c_timeout = reply[15];
  s.address = static_cast<std::uint16_t>(reply[16] | (reply[17] << 8));
  s.nack = (reply[20] & 0x40) != 0;
  s.scl_high = reply[22] != 0;
  s.sda_high = reply[23] != 0;
  s.read_pending = reply[25];
  s.hardware_revision = {static_cast<char>(reply[46]), static_cast<char>(reply[47])};
  s.firmware_revision = {static_cast<char>(reply[48]), static_cast<char>(reply[49])};
  return s;
}

DataChunk decode_get_i2c_data(const HidReport& reply) {
  DataChunk c;
  c.result = reply[1];
  c.engine_state = reply[2];
  c.count = reply[3];
  if (c.count != get_data_count_error && c.count <= max_chunk_bytes)
    c.data = std::span<const std::uint8_t>(reply.data() + 4, c.count);
  return c;
}

std::string engine_state_name(std::uint8_t state) {
  const char* name = nullptr;
  switch (state) {
    case state_idle:
      name = "idle";
      break;
    case 0x10:
      name = "sending START";
      break;
    case 0x11:
      name = "START acknowledged";
      break;
    case state_start_timeout:
      name = "START timeout";
      break;
    case 0x15:
      name = "sending repeated START";
      break;
    case 0x16:
      name = "repeated START acknowledged";
      break;
    case state_repeated_start_timeout:
      name = "repeated START timeout";
      break;
    case 0x20:
      name = "sending address";
      break;
    case state_address_wait_send:
      name = "address waiting to send";
      break;
    case 0x22:
      name = "address acknowledged";
      break;
    case state_address_timeout:
      name = "address timeout";
      break;
    case state_address_nack_stop_pending:
      name = "address NACK, STOP pending";
      break;
    case state_address_nack:
      name = "address NACK";
      break;
    case state_write_data:
      name = "sending data";
      break;
    case state_write_data_wait_send:
      name = "data waiting to send";
      break;
    case state_write_data_ack:
      name = "data acknowledged";
      break;
    case state_write_data_wait_ack:
      name = "waiting for data ACK";
      break;
    case state_write_data_timeout:
      name = "data write timeout";
      break;
    case state_write_end_no_stop:
      name = "write done, bus held (no STOP)";
      break;
    case state_read_data:
      name = "reading";
      break;
    case state_read_data_rcen:
      name = "reading (RCEN)";
      break;
    case state_read_data_timeout:
      name = "read timeout";
      break;
    case state_read_data_ack:
      name = "read acknowledged";
      break;
    case state_read_buffer_more:
      name = "read chunk ready, more to come";
      break;
    case state_read_buffer_last:
      name = "read chunk ready, complete";
      break;
    case state_stop:
      name = "sending STOP";
      break;
    case state_stop_wait:
      name = "waiting to send STOP";
      break;
    case state_stop_timeout:
      name = "STOP timeout";
      break;
    default:
      break;
  }
  return name ? fmt::format("0x{:02X} ({})", state, name) : fmt::format("0x{:02X}", state);
}

}  // namespace hh::sensors::mcp2221
