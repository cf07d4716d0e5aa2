// SPDX-License-Identifier: MIT
// The MCP2221A driver against the simulated MCP2221A: the exact reports it sends, chunking, NACK, bus
// stuck, a lost or mismatched reply, unplugging, and busy engines.
#include "sensors/mcp2221_bridge.hpp"

#include <algorithm>
#include <numeric>

#include <catch2/catch.hpp>

#include "sensors/sim/sim_mcp2221.hpp"
#include "test_support.hpp"

using namespace hh;
using namespace hh::sensors;
namespace m = hh::sensors::mcp2221;

namespace {

struct Fixture {
  explicit Fixture(double round_trip_s = 1e-3, Mcp2221Options options = {})
      : device(clock, test::sim_params(round_trip_s, "T1")) {
    auto ram_target = std::make_unique<test::RamTarget>(0x50);
    ram = ram_target.get();
    device.attach(std::move(ram_target));
    auto rec = std::make_unique<test::RecordingHid>(device);
    recorder = rec.get();
    bridge = std::make_unique<Mcp2221Bridge>(std::move(rec), clock, options);
  }
  VirtualClock clock;
  sim::SimMcp2221 device;
  test::RamTarget* ram = nullptr;
  test::RecordingHid* recorder = nullptr;
  std::unique_ptr<Mcp2221Bridge> bridge;
};

}  // namespace

TEST_CASE("Opening the bridge sets 400 kHz first, as Linux does, then reads the lines; no cancel",
          "[mcp2221][bridge]") {
  Fixture f;
  REQUIRE(f.recorder->sent.size() == 2);
  // hid-mcp2221's probe (mcp_set_i2c_speed): the speed is the first command, before any look at the engine.
  CHECK(f.recorder->sent[0][0] == 0x10);
  CHECK(f.recorder->sent[0][2] == 0x00);  // no cancel: it would stall an engine never used
  CHECK(f.recorder->sent[0][3] == 0x20);
  CHECK(f.recorder->sent[0][4] == 27);
  CHECK(f.recorder->sent[1][0] == 0x10);  // then the status: SCL and SDA high?
  CHECK(f.recorder->sent[1][2] == 0x00);
  CHECK(f.recorder->sent[1][3] == 0x00);
  CHECK(f.device.divider() == 27);
  CHECK(f.bridge->speed_hz() == Approx(400000));
  CHECK(f.device.engine_state() == m::state_idle);
}

TEST_CASE("Opening a bridge an earlier program left mid-transfer: the speed refused, then one cancel, then set",
          "[mcp2221][bridge]") {
  VirtualClock clock;
  sim::SimMcp2221 device(clock, test::sim_params(1e-3, "T2"));
  auto ram_target = std::make_unique<test::RamTarget>(0x50);
  test::RamTarget* ram = ram_target.get();
  device.attach(std::move(ram_target));
  // The earlier program asked for 4 bytes and died before collecting them: a read pending in the engine.
  HidReport reply{};
  device.write_report(m::encode_i2c_read(m::cmd_i2c_read, 0x50, 4));
  REQUIRE(device.read_report(reply, 0.1));
  REQUIRE(reply[1] == m::result_ok);
  clock.advance_s(0.01);
  auto rec = std::make_unique<test::RecordingHid>(device);
  test::RecordingHid* recorder = rec.get();
  Mcp2221Bridge bridge(std::move(rec), clock);
  REQUIRE(recorder->sent.size() >= 3);
  CHECK(recorder->sent[0][3] == 0x20);  // the speed first: refused while the read is pending
  CHECK(recorder->received[0][3] == m::speed_rejected);
  int cancels = 0;
  for (const auto& r : recorder->sent) cancels += r[0] == 0x10 && r[2] == 0x10 ? 1 : 0;
  CHECK(cancels == 1);  // only once the chip said it is busy
  CHECK(device.divider() == 27);
  ram->memory[3] = 0x5A;
  CHECK(read_register(bridge, 0x50, 3) == 0x5A);
}

TEST_CASE("A register read is 0x94 + 0x93 + 0x40, bytes as in the command tables", "[mcp2221][bridge]") {
  Fixture f;
  for (int i = 0; i < 9; ++i) f.ram->memory[0x24 + i] = static_cast<std::uint8_t>(0x10 + i);
  f.recorder->sent.clear();
  std::array<std::uint8_t, 9> out{};
  read_registers(*f.bridge, 0x50, 0x24, out);
  for (int i = 0; i < 9; ++i) CHECK(out[static_cast<std::size_t>(i)] == 0x10 + i);
  REQUIRE(f.recorder->sent.size() == 3);
  const auto& w = f.recorder->sent[0];
  CHECK((std::array<int, 5>{w[0], w[1], w[2], w[3], w[4]} == std::array<int, 5>{0x94, 0x01, 0x00, 0xA0, 0x24}));
  const auto& r = f.recorder->sent[1];
  CHECK((std::array<int, 4>{r[0], r[1], r[2], r[3]} == std::array<int, 4>{0x93, 0x09, 0x00, 0xA1}));
  CHECK(f.recorder->sent[2][0] == 0x40);
  // The reply that carried the data.
  const auto& data = f.recorder->received.back();
  CHECK(data[2] == m::state_read_buffer_last);
  CHECK(data[3] == 9);
}

TEST_CASE("A write is one 0x90 per 60 bytes, then a status check of the ACKs", "[mcp2221][bridge]") {
  Fixture f;
  f.recorder->sent.clear();
  write_register(*f.bridge, 0x50, 0x10, 0xAB);
  CHECK(f.ram->memory[0x10] == 0xAB);
  REQUIRE(f.recorder->sent.size() == 2);
  CHECK(f.recorder->sent[0][0] == 0x90);
  CHECK(f.recorder->sent[0][1] == 2);
  CHECK(f.recorder->sent[0][3] == 0xA0);
  CHECK(f.recorder->sent[0][4] == 0x10);
  CHECK(f.recorder->sent[0][5] == 0xAB);
  CHECK(f.recorder->sent[1][0] == 0x10);
}

TEST_CASE("Transfers longer than 60 bytes are chunked both ways", "[mcp2221][bridge]") {
  Fixture f;
  std::vector<std::uint8_t> payload(131);  // pointer + 130 data bytes: chunks of 60, 60, 11
  payload[0] = 0x00;
  for (std::size_t i = 1; i < payload.size(); ++i) payload[i] = static_cast<std::uint8_t>(i * 7);
  f.recorder->sent.clear();
  f.bridge->write(0x50, payload);
  std::vector<std::size_t> chunk_offsets;
  int data_reports = 0;
  for (const auto& r : f.recorder->sent) {
    if (r[0] != 0x90) continue;
    ++data_reports;
    CHECK(r[1] == 131);  // every chunk repeats the total
    CHECK(r[2] == 0);
  }
  // At 400 kHz 60 bytes take 1.35 ms, more than a 1 ms round trip: the chip answers "busy" and the chunk is
  // sent again, so there are at least three.
  CHECK(data_reports >= 3);
  CHECK(f.ram->writes == 1);
  for (std::size_t i = 1; i < payload.size(); ++i) CHECK(f.ram->memory[i - 1] == payload[i]);

  std::vector<std::uint8_t> back(130);
  f.recorder->sent.clear();
  read_registers(*f.bridge, 0x50, 0x00, back);
  for (std::size_t i = 0; i < back.size(); ++i) CHECK(back[i] == payload[i + 1]);
  int gets = 0;
  for (const auto& r : f.recorder->sent) gets += r[0] == 0x40;
  CHECK(gets >= 3);  // 60 + 60 + 10
}

TEST_CASE("With no USB latency the driver polls a busy engine until the bytes are out", "[mcp2221][bridge]") {
  Mcp2221Options options;
  options.i2c_speed_hz = 100000;
  Fixture f(0.0, options);
  std::vector<std::uint8_t> payload(200, 0x5A);
  payload[0] = 0;
  const double t0 = f.clock.now_s();
  f.bridge->write(0x50, payload);
  // 201 bytes × 9 bits at 100 kHz = 18.1 ms of wire time, all waited for in virtual time.
  CHECK(f.clock.now_s() - t0 >= 201 * 9 / 100e3);
  CHECK(f.ram->memory[198] == 0x5A);
}

TEST_CASE("An absent address is a NACK, the engine is cancelled and the bus keeps working", "[mcp2221][bridge]") {
  Fixture f;
  std::array<std::uint8_t, 2> out{};
  try {
    read_registers(*f.bridge, 0x21, 0x00, out);
    FAIL("no error");
  } catch (const I2cError& e) {
    CHECK(e.kind == I2cError::Kind::nack);
    CHECK(e.address == 0x21);
    CHECK_THAT(e.what(), Catch::Contains("no ACK from I2C address 0x21"));
  }
  CHECK(f.device.engine_state() == m::state_idle);
  CHECK_THROWS_AS(write_register(*f.bridge, 0x22, 0, 0), I2cError);
  CHECK(f.device.engine_state() == m::state_idle);
  f.ram->memory[3] = 0x77;
  CHECK(read_register(*f.bridge, 0x50, 3) == 0x77);
  // A target that stops acknowledging.
  f.ram->ack = false;
  try {
    write_register(*f.bridge, 0x50, 0, 1);
    FAIL("no error");
  } catch (const I2cError& e) {
    CHECK(e.kind == I2cError::Kind::nack);
  }
}

TEST_CASE("A bus held low is refused with a clear message until it is freed", "[mcp2221][bridge]") {
  Fixture f;
  f.ram->sda_low = true;
  try {
    (void)read_register(*f.bridge, 0x50, 0);
    FAIL("no error");
  } catch (const I2cError& e) {
    CHECK(e.kind == I2cError::Kind::bus_stuck);
    CHECK_THAT(e.what(), Catch::Contains("I2C bus stuck: SDA held low") && Catch::Contains("power-cycle"));
  }
  // Refused again without touching the target.
  CHECK_THROWS_AS(write_register(*f.bridge, 0x50, 0, 0), I2cError);
  f.ram->sda_low = false;  // the sensor board was power-cycled
  f.ram->memory[9] = 0x42;
  CHECK(read_register(*f.bridge, 0x50, 9) == 0x42);
}

TEST_CASE("Opening a bridge whose bus is stuck fails", "[mcp2221][bridge]") {
  VirtualClock clock;
  sim::SimMcp2221 device(clock);
  auto ram = std::make_unique<test::RamTarget>(0x50);
  ram->sda_low = true;
  device.attach(std::move(ram));
  CHECK_THROWS_WITH(Mcp2221Bridge(std::make_unique<test::HidRef>(device), clock), Catch::Contains("SDA held low"));
}

TEST_CASE("A lost reply and a reply out of step are transport errors", "[mcp2221][bridge]") {
  Fixture f;
  f.recorder->drop_next_reply = true;
  try {
    (void)read_register(*f.bridge, 0x50, 0);
    FAIL("no error");
  } catch (const I2cError& e) {
    CHECK(e.kind == I2cError::Kind::transport);
    CHECK_THAT(e.what(), Catch::Contains("no reply to command 0x94"));
  }
  f.recorder->corrupt_next_echo = true;
  CHECK_THROWS_WITH(read_register(*f.bridge, 0x50, 0), Catch::Contains("out of step"));
}

TEST_CASE("An unplugged bridge is a hardware error", "[mcp2221][bridge]") {
  Fixture f;
  f.device.set_unplug_at_s(f.clock.now_s());
  CHECK_THROWS_WITH(read_register(*f.bridge, 0x50, 0), Catch::Contains("unplugged"));
}

TEST_CASE("Simulated MCP2221A pitfalls", "[mcp2221][sim]") {
  VirtualClock clock;
  sim::SimMcp2221 device(clock, test::sim_params(0.0, "T"));
  device.attach(std::make_unique<test::RamTarget>(0x50));
  HidReport reply{};
  auto send = [&](const HidReport& r) {
    device.write_report(r);
    REQUIRE(device.read_report(reply, 0.1));
    CHECK(reply[0] == r[0]);
  };
  SECTION("a cancel on an engine never used stalls it (EasyMCP2221)") {
    send(m::encode_status(true));
    CHECK(device.engine_state() == m::state_stop_timeout);
  }
  SECTION("after a no-stop write only a repeated start is accepted") {
    const std::array<std::uint8_t, 1> pointer{0};
    send(m::encode_i2c_write(m::cmd_i2c_write_no_stop, 0x50, 1, pointer));
    clock.advance_s(1e-3);
    CHECK(device.engine_state() == m::state_write_end_no_stop);
    send(m::encode_i2c_read(m::cmd_i2c_read, 0x50, 1));
    CHECK(reply[1] == m::result_busy);
    CHECK(reply[2] == m::state_write_end_no_stop);
    send(m::encode_i2c_read(m::cmd_i2c_read_repeated_start, 0x50, 1));
    CHECK(reply[1] == m::result_ok);
  }
  SECTION("a zero-length read is refused; data asked for before any read is an error") {
    send(m::encode_i2c_read(m::cmd_i2c_read, 0x50, 0));
    CHECK(reply[1] == m::result_busy);
    send(m::encode_get_i2c_data());
    CHECK(reply[1] == m::result_get_data_error);
    CHECK(reply[3] == m::get_data_count_error);
  }
  SECTION("a speed change is refused while a transfer is pending") {
    send(m::encode_i2c_read(m::cmd_i2c_read, 0x50, 4));
    send(m::encode_status(false, 27));
    CHECK(reply[3] == m::speed_rejected);
  }
  SECTION("a reset command gets no reply") {
    device.write_report(m::encode_reset_chip());
    CHECK_FALSE(device.read_report(reply, 0.01));
  }
}

namespace {

// A bridge on a simulated chip whose every transfer starts late (the firmware busy elsewhere), with every
// reply kept: the engine states 0x21 and 0x24 show up in the replies the driver gets.
struct SlowStartFixture {
  explicit SlowStartFixture(double slow_start_s = 1.5e-3) : device(clock, params(slow_start_s)) {
    auto ram_target = std::make_unique<test::RamTarget>(0x50);
    ram = ram_target.get();
    device.attach(std::move(ram_target));
    auto rec = std::make_unique<test::RecordingHid>(device);
    recorder = rec.get();
    bridge = std::make_unique<Mcp2221Bridge>(std::move(rec), clock);
  }
  static sim::SimMcp2221Params params(double slow_start_s) {
    sim::SimMcp2221Params p;
    p.serial_number = "SLOW";
    p.slow_start_latency_s = slow_start_s;
    p.slow_start_every = 1;
    return p;
  }
  [[nodiscard]] bool saw_state(std::uint8_t state, std::size_t byte) const {
    return std::any_of(recorder->received.begin(), recorder->received.end(),
                       [&](const HidReport& r) { return r[byte] == state; });
  }
  VirtualClock clock;
  sim::SimMcp2221 device;
  test::RamTarget* ram = nullptr;
  test::RecordingHid* recorder = nullptr;
  std::unique_ptr<Mcp2221Bridge> bridge;
};

}  // namespace

TEST_CASE("Engine state 0x21 (address not yet sent) is polled as busy, not taken for a NACK", "[mcp2221][bridge]") {
  SlowStartFixture f;
  for (int i = 0; i < 9; ++i) f.ram->memory[0x24 + i] = static_cast<std::uint8_t>(0x30 + i);
  f.recorder->received.clear();
  std::array<std::uint8_t, 9> out{};
  read_registers(*f.bridge, 0x50, 0x24, out);
  for (int i = 0; i < 9; ++i) CHECK(out[static_cast<std::size_t>(i)] == 0x30 + i);
  // The repeated-start read was refused "busy" with the engine at 0x21 at least once before it was taken.
  const bool refused_at_0x21 =
      std::any_of(f.recorder->received.begin(), f.recorder->received.end(), [](const auto& r) {
        return r[0] == m::cmd_i2c_read_repeated_start && r[1] == m::result_busy && r[2] == m::state_address_wait_send;
      });
  CHECK(refused_at_0x21);
  // A write: the status poll sees 0x21 in byte 8, and the write completes.
  f.recorder->received.clear();
  write_register(*f.bridge, 0x50, 0x05, 0x66);
  CHECK(f.ram->memory[0x05] == 0x66);
  CHECK(f.saw_state(m::state_address_wait_send, 8));
}

TEST_CASE("Engine state 0x24 (NACK, STOP pending) is polled until 0x25, which is the NACK", "[mcp2221][bridge]") {
  SlowStartFixture f;
  f.recorder->received.clear();
  try {
    write_register(*f.bridge, 0x33, 0, 1);
    FAIL("no error");
  } catch (const I2cError& e) {
    CHECK(e.kind == I2cError::Kind::nack);
    CHECK_THAT(e.what(), Catch::Contains("no ACK from I2C address 0x33"));
  }
  CHECK(f.saw_state(m::state_address_nack_stop_pending, 8));
  CHECK(f.saw_state(m::state_address_nack, 8));
  // The read path: the data request sees 0x21, then 0x24, then 0x25.
  f.recorder->received.clear();
  std::array<std::uint8_t, 2> out{};
  try {
    read_registers(*f.bridge, 0x33, 0, out);
    FAIL("no error");
  } catch (const I2cError& e) {
    CHECK(e.kind == I2cError::Kind::nack);
  }
  CHECK(f.saw_state(m::state_address_nack_stop_pending, 2));
  CHECK(f.device.engine_state() == m::state_idle);  // cancelled after the failure
  CHECK(read_register(*f.bridge, 0x50, 0) == 0);
}

TEST_CASE("An engine that never leaves 0x21 before the deadline is a timeout, not a NACK", "[mcp2221][bridge]") {
  SlowStartFixture f(/*slow_start_s=*/0.2);  // longer than the 50 ms transfer deadline
  try {
    (void)read_register(*f.bridge, 0x50, 0);
    FAIL("no error");
  } catch (const I2cError& e) {
    CHECK(e.kind == I2cError::Kind::timeout);
    CHECK_THAT(e.what(), Catch::Contains("0x21"));
  }
}

TEST_CASE("In the simulator's ordinary timing some transfers show 0x21 and the driver rides through",
          "[mcp2221][bridge]") {
  Fixture f;  // default parameters: every fourth transfer starts late
  f.recorder->received.clear();
  for (int i = 0; i < 40; ++i) {
    f.ram->memory[7] = static_cast<std::uint8_t>(i);
    CHECK(read_register(*f.bridge, 0x50, 7) == i);
  }
  // Replies to a read request or to Get I2C Data that show the engine still at 0x21.
  const auto at_0x21 = std::count_if(f.recorder->received.begin(), f.recorder->received.end(), [](const auto& r) {
    return r[0] != m::cmd_status_set_parameters && r[1] != m::result_ok && r[2] == m::state_address_wait_send;
  });
  CHECK(at_0x21 >= 10);  // 80 transfers, one in four late
}
