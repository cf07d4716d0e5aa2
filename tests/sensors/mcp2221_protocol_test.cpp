// SPDX-License-Identifier: MIT
// MCP2221A report encoding and decoding against byte sequences written out from the datasheet's command
// tables (DS20005565: Status/Set Parameters 3-1/3-2, I2C Write Data 3-5, I2C Read Data 3-11, Get I2C Data
// 3-13, Reset 3-43), as the Linux driver and EasyMCP2221 lay them out.
#include "sensors/mcp2221_protocol.hpp"

#include <initializer_list>
#include <vector>

#include <catch2/catch.hpp>

#include "common/errors.hpp"
#include "sensors/hidapi_device.hpp"

using namespace hh::sensors;
namespace m = hh::sensors::mcp2221;

namespace {
// The expected report: the given leading bytes, zeros after.
HidReport bytes(std::initializer_list<int> leading) {
  HidReport r{};
  std::size_t i = 0;
  for (int b : leading) r[i++] = static_cast<std::uint8_t>(b);
  return r;
}
}  // namespace

TEST_CASE("Status/Set Parameters requests", "[mcp2221][protocol]") {
  CHECK(m::encode_status() == bytes({0x10}));
  // Cancel: byte 2 = 0x10.
  CHECK(m::encode_status(true) == bytes({0x10, 0x00, 0x10}));
  // Set speed: byte 3 = 0x20, byte 4 = divider (12 MHz / f − 3): 400 kHz → 27 (0x1B), 100 kHz → 117 (0x75).
  CHECK(m::encode_status(false, m::speed_divider(400000)) == bytes({0x10, 0x00, 0x00, 0x20, 0x1B}));
  CHECK(m::encode_status(false, m::speed_divider(100000)) == bytes({0x10, 0x00, 0x00, 0x20, 0x75}));
}

// 12 MHz / (divider + 3), as Microchip's own MCP2221 library ("27 for 400 KHz"), Linux hid-mcp2221 and
// Adafruit's driver compute it; EasyMCP2221's − 2 would give 28 and 118.
TEST_CASE("I2C speed divider", "[mcp2221][protocol]") {
  CHECK(m::speed_divider(400000) == 27);
  CHECK(m::speed_divider(100000) == 117);
  CHECK(m::speed_hz(27) == Approx(400000.0));
  CHECK(m::speed_hz(117) == Approx(100000.0));
  // Off the round figures the divider rounds to the nearest step: 12 MHz / 250 kHz = 48 → 45.
  CHECK(m::speed_divider(250000) == 45);
  CHECK(m::speed_divider(47000) == 252);
  CHECK_THROWS_AS(m::speed_divider(1000000), std::invalid_argument);
  CHECK_THROWS_AS(m::speed_divider(10000), std::invalid_argument);
}

TEST_CASE("I2C write requests: length LE, address << 1, data from byte 4", "[mcp2221][protocol]") {
  // RM3100 POLL: write 0x70 to register 0x00 of 0x20.
  const std::vector<std::uint8_t> poll{0x00, 0x70};
  CHECK(m::encode_i2c_write(m::cmd_i2c_write, 0x20, 2, poll) == bytes({0x90, 0x02, 0x00, 0x40, 0x00, 0x70}));
  // Register pointer for a repeated-start read: 0x94 (no STOP).
  const std::vector<std::uint8_t> pointer{0x24};
  CHECK(m::encode_i2c_write(m::cmd_i2c_write_no_stop, 0x20, 1, pointer) == bytes({0x94, 0x01, 0x00, 0x40, 0x24}));
  CHECK(m::encode_i2c_write(m::cmd_i2c_write_repeated_start, 0x30, 1, pointer) ==
        bytes({0x92, 0x01, 0x00, 0x60, 0x24}));
  // A 300-byte transfer: every chunk repeats the total length, 300 = 0x012C.
  const std::vector<std::uint8_t> chunk(60, 0xA5);
  const HidReport r = m::encode_i2c_write(m::cmd_i2c_write, 0x50, 300, chunk);
  CHECK(r[0] == 0x90);
  CHECK(r[1] == 0x2C);
  CHECK(r[2] == 0x01);
  CHECK(r[3] == 0xA0);
  CHECK(r[4] == 0xA5);
  CHECK(r[63] == 0xA5);
  const std::vector<std::uint8_t> too_long(61, 0);
  CHECK_THROWS_AS(m::encode_i2c_write(m::cmd_i2c_write, 0x50, 61, too_long), std::invalid_argument);
}

TEST_CASE("I2C read and Get I2C Data requests", "[mcp2221][protocol]") {
  // Nine result bytes of the RM3100 with a repeated start: 0x93, length 9, read address byte 0x41.
  CHECK(m::encode_i2c_read(m::cmd_i2c_read_repeated_start, 0x20, 9) == bytes({0x93, 0x09, 0x00, 0x41}));
  CHECK(m::encode_i2c_read(m::cmd_i2c_read, 0x30, 0x0107) == bytes({0x91, 0x07, 0x01, 0x61}));
  CHECK(m::encode_get_i2c_data() == bytes({0x40}));
  CHECK(m::encode_reset_chip() == bytes({0x70, 0xAB, 0xCD, 0xEF}));
}

TEST_CASE("Status reply decoding", "[mcp2221][protocol]") {
  HidReport reply{};
  reply[0] = 0x10;
  reply[2] = 0x11;  // cancel: already idle
  reply[3] = 0x20;  // speed accepted
  reply[4] = 0x1C;
  reply[8] = 0x25;  // engine: address NACK
  reply[9] = 0x2C;
  reply[10] = 0x01;
  reply[11] = 0x3C;
  reply[13] = 7;
  reply[14] = 0x1C;
  reply[16] = 0x40;
  reply[20] = 0x40;  // NACK bit
  reply[22] = 1;     // SCL high
  reply[23] = 0;     // SDA low
  reply[25] = 1;
  reply[46] = 'A';
  reply[47] = '6';
  reply[48] = '1';
  reply[49] = '2';
  const m::Status s = m::decode_status(reply);
  CHECK(s.cancel_result == m::cancel_already_idle);
  CHECK(s.speed_result == m::speed_accepted);
  CHECK(s.requested_divider == 28);
  CHECK(s.engine_state == m::state_address_nack);
  CHECK(s.requested_length == 300);
  CHECK(s.transferred_length == 60);
  CHECK(s.buffer_counter == 7);
  CHECK(s.divider == 28);
  CHECK(s.address == 0x40);
  CHECK(s.nack);
  CHECK(s.scl_high);
  CHECK_FALSE(s.sda_high);
  CHECK(s.read_pending == 1);
  CHECK(s.hardware_revision == "A6");
  CHECK(s.firmware_revision == "12");
  reply[20] = 0xBF;  // every bit but 6
  CHECK_FALSE(m::decode_status(reply).nack);
}

TEST_CASE("Get I2C Data reply decoding", "[mcp2221][protocol]") {
  const HidReport last = bytes({0x40, 0x00, 0x55, 0x03, 0xAA, 0xBB, 0xCC, 0xDD});
  const m::DataChunk c = m::decode_get_i2c_data(last);
  CHECK(c.result == 0);
  CHECK(c.engine_state == m::state_read_buffer_last);
  REQUIRE(c.data.size() == 3);
  CHECK(c.data[0] == 0xAA);
  CHECK(c.data[2] == 0xCC);
  const m::DataChunk error = m::decode_get_i2c_data(bytes({0x40, 0x41, 0x25, 127, 0xAA}));
  CHECK(error.result == m::result_get_data_error);
  CHECK(error.count == m::get_data_count_error);
  CHECK(error.data.empty());
}

TEST_CASE("Engine state names", "[mcp2221][protocol]") {
  CHECK(m::engine_state_name(0x25) == "0x25 (address NACK)");
  CHECK(m::engine_state_name(0x45) == "0x45 (write done, bus held (no STOP))");
  CHECK(m::engine_state_name(0x99) == "0x99");
}

TEST_CASE("hidapi output framing: report ID 0 then the 64 bytes", "[mcp2221][protocol]") {
  const HidReport r = bytes({0x91, 0x01, 0x00, 0x41});
  const auto buffer = hidapi_output_buffer(r);
  REQUIRE(buffer.size() == 65);
  CHECK(buffer[0] == 0x00);
  CHECK(buffer[1] == 0x91);
  CHECK(buffer[4] == 0x41);
  CHECK(buffer[64] == 0x00);
}

TEST_CASE("Choosing a bridge", "[mcp2221][hidapi]") {
  const std::vector<HidDeviceInfo> none;
  CHECK_THROWS_AS(choose_mcp2221_bridge(none, std::nullopt), hh::HardwareError);
  const std::vector<HidDeviceInfo> two{{"/dev/hidraw1", "0001", "", "", 2}, {"/dev/hidraw4", "0002", "", "", 2}};
  CHECK(choose_mcp2221_bridge(two, std::string("0002")).path == "/dev/hidraw4");
  CHECK(choose_mcp2221_bridge(two, std::string("/dev/hidraw1")).serial_number == "0001");
  CHECK_THROWS_AS(choose_mcp2221_bridge(two, std::nullopt), hh::InputError);
  CHECK_THROWS_WITH(choose_mcp2221_bridge(two, std::string("0003")),
                    Catch::Contains("no MCP2221A bridge with serial number or path '0003'"));
  CHECK(choose_mcp2221_bridge({two[0]}, std::nullopt).serial_number == "0001");
}
