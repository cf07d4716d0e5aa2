// SPDX-License-Identifier: MIT
#pragma once
// MCP2221/MCP2221A HID command reports for I2C (Microchip DS20005565, tables 3-1 to 3-45, as read by the Linux
// hid-mcp2221 driver and EasyMCP2221; see docs/hardware.md, "MCP2221A"). Every command is one 64-byte output
// report; the device answers each with one 64-byte input report whose byte 0 echoes the command code.
// Pure encoding and decoding: no I/O here, so the byte layouts are tested against the datasheet tables.
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "sensors/hid_device.hpp"

namespace hh::sensors::mcp2221 {

// Command codes (byte 0).
inline constexpr std::uint8_t cmd_status_set_parameters = 0x10;
inline constexpr std::uint8_t cmd_get_i2c_data = 0x40;
inline constexpr std::uint8_t cmd_reset_chip = 0x70;
inline constexpr std::uint8_t cmd_i2c_write = 0x90;                 // START ... STOP
inline constexpr std::uint8_t cmd_i2c_read = 0x91;                  // START ... STOP
inline constexpr std::uint8_t cmd_i2c_write_repeated_start = 0x92;  // repeated START ... STOP
inline constexpr std::uint8_t cmd_i2c_read_repeated_start = 0x93;   // repeated START ... STOP
inline constexpr std::uint8_t cmd_i2c_write_no_stop = 0x94;         // START ... (bus held)

// Status/Set Parameters sub-commands: byte 2 = cancel, byte 3 = set speed (divider in byte 4).
inline constexpr std::uint8_t sub_cancel_transfer = 0x10;
inline constexpr std::uint8_t sub_set_speed = 0x20;
// Status reply byte 2 (cancel) and byte 3 (speed) results.
inline constexpr std::uint8_t cancel_marked = 0x10;
inline constexpr std::uint8_t cancel_already_idle = 0x11;
inline constexpr std::uint8_t speed_accepted = 0x20;
inline constexpr std::uint8_t speed_rejected = 0x21;

// Reply byte 1.
inline constexpr std::uint8_t result_ok = 0x00;
inline constexpr std::uint8_t result_busy = 0x01;            // I2C commands: engine busy, command ignored
inline constexpr std::uint8_t result_get_data_error = 0x41;  // Get I2C Data: nothing to give / read failed
inline constexpr std::uint8_t get_data_count_error = 127;    // Get I2C Data byte 3 when the read failed

// I2C engine states (byte 2 of I2C replies, byte 8 of the status reply). Names after EasyMCP2221.
inline constexpr std::uint8_t state_idle = 0x00;
inline constexpr std::uint8_t state_start_timeout = 0x12;
inline constexpr std::uint8_t state_repeated_start_timeout = 0x17;
inline constexpr std::uint8_t state_address_wait_send = 0x21;
inline constexpr std::uint8_t state_address_timeout = 0x23;
inline constexpr std::uint8_t state_address_nack_stop_pending = 0x24;
inline constexpr std::uint8_t state_address_nack = 0x25;  // address NACKed, STOP sent: "device not present"
inline constexpr std::uint8_t state_write_data = 0x40;
inline constexpr std::uint8_t state_write_data_wait_send = 0x41;
inline constexpr std::uint8_t state_write_data_ack = 0x42;
inline constexpr std::uint8_t state_write_data_wait_ack = 0x43;
inline constexpr std::uint8_t state_write_data_timeout = 0x44;
inline constexpr std::uint8_t state_write_end_no_stop = 0x45;  // after 0x94: bus held for a repeated start
inline constexpr std::uint8_t state_read_data = 0x50;
inline constexpr std::uint8_t state_read_data_rcen = 0x51;
inline constexpr std::uint8_t state_read_data_timeout = 0x52;
inline constexpr std::uint8_t state_read_data_ack = 0x53;
inline constexpr std::uint8_t state_read_buffer_more = 0x54;  // chunk ready, more to come
inline constexpr std::uint8_t state_read_buffer_last = 0x55;  // chunk ready, read complete
inline constexpr std::uint8_t state_stop = 0x60;
inline constexpr std::uint8_t state_stop_wait = 0x61;
inline constexpr std::uint8_t state_stop_timeout = 0x62;

// Data bytes per report, each way.
inline constexpr std::size_t max_chunk_bytes = 60;
inline constexpr std::uint16_t max_transfer_bytes = 65535;

// SCL = 12 MHz / (divider + 3): Microchip's own MCP2221 library computes the divider as 48 MHz / (4 f) − 3
// ("27 for 400 KHz"), and Linux hid-mcp2221 and Adafruit's driver agree; EasyMCP2221's − 2 is one step
// faster than asked (docs/hardware.md, "MCP2221A").
inline constexpr double i2c_reference_clock_hz = 12.0e6;
[[nodiscard]] std::uint8_t speed_divider(int scl_hz);  // throws std::invalid_argument outside 47–400 kHz
[[nodiscard]] double speed_hz(std::uint8_t divider);

// Output reports.
[[nodiscard]] HidReport encode_status(bool cancel_transfer = false, std::optional<std::uint8_t> divider = {});
// One chunk of a write: bytes 1–2 total length (LE), byte 3 address<<1, bytes 4.. the chunk (<= 60 bytes).
[[nodiscard]] HidReport encode_i2c_write(std::uint8_t command, std::uint8_t address, std::uint16_t total_length,
                                         std::span<const std::uint8_t> chunk);
// A read request: bytes 1–2 length (LE), byte 3 the read address byte (address<<1 | 1).
[[nodiscard]] HidReport encode_i2c_read(std::uint8_t command, std::uint8_t address, std::uint16_t length);
[[nodiscard]] HidReport encode_get_i2c_data();
[[nodiscard]] HidReport encode_reset_chip();  // 0x70 AB CD EF: the chip re-enumerates and sends no reply

// Status/Set Parameters reply (datasheet Table 3-2).
struct Status {
  std::uint8_t cancel_result = 0;        // byte 2
  std::uint8_t speed_result = 0;         // byte 3
  std::uint8_t requested_divider = 0;    // byte 4
  std::uint8_t engine_state = 0;         // byte 8
  std::uint16_t requested_length = 0;    // bytes 9–10
  std::uint16_t transferred_length = 0;  // bytes 11–12
  std::uint8_t buffer_counter = 0;       // byte 13
  std::uint8_t divider = 0;              // byte 14: speed in force
  std::uint8_t i2c_timeout = 0;          // byte 15
  std::uint16_t address = 0;             // bytes 16–17: address byte in use
  bool nack = false;                     // byte 20 bit 6: last address/data byte was not acknowledged
  bool scl_high = true;                  // byte 22
  bool sda_high = true;                  // byte 23
  std::uint8_t read_pending = 0;         // byte 25
  std::string hardware_revision;         // bytes 46–47, ASCII
  std::string firmware_revision;         // bytes 48–49, ASCII
};
[[nodiscard]] Status decode_status(const HidReport& reply);

// Get I2C Data reply: byte 1 result, byte 2 engine state, byte 3 count (127 = error), bytes 4.. data.
struct DataChunk {
  std::uint8_t result = 0;
  std::uint8_t engine_state = 0;
  std::uint8_t count = 0;
  std::span<const std::uint8_t> data;  // points into the reply; empty when count is 0 or 127
};
[[nodiscard]] DataChunk decode_get_i2c_data(const HidReport& reply);

// e.g. "0x25 (address NACK)".
[[nodiscard]] std::string engine_state_name(std::uint8_t state);

}  // namespace hh::sensors::mcp2221
