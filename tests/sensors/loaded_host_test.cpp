// SPDX-License-Identifier: MIT
// A loaded host in real time: the process is descheduled for a while between two bus transfers, or between two
// polls of the MCP2221A. The chips are not late because the host was, so neither driver may report "data not
// ready", nor the bridge an I2C timeout, for it.
#include <cstdint>
#include <optional>

#include <catch2/catch.hpp>

#include "sensors/mcp2221_bridge.hpp"
#include "sensors/mcp2221_protocol.hpp"
#include "sensors/mmc5983_driver.hpp"
#include "sensors/mmc5983_registers.hpp"
#include "sensors/rm3100_driver.hpp"
#include "sensors/rm3100_registers.hpp"
#include "sensors/sim/sim_mcp2221.hpp"
#include "test_support.hpp"

using namespace hh;
using namespace hh::sensors;
namespace m = hh::sensors::mmc5983;
namespace r = hh::sensors::rm3100;
namespace mcp = hh::sensors::mcp2221;

namespace {

// Forwards to the simulated bridge; once, the host "sleeps" `stall_s` of (virtual) time: after the reply of
// the n-th read of one register, or before the n-th write to one register reaches the chip.
class StallingBus final : public I2cBus {
 public:
  StallingBus(I2cBus& inner, VirtualClock& clock) : inner_(inner), clock_(clock) {}
  void write(std::uint8_t address, std::span<const std::uint8_t> data) override {
    if (before_write && data[0] == *before_write && --countdown == 0) clock_.advance_s(stall_s);
    inner_.write(address, data);
  }
  void read(std::uint8_t address, std::span<std::uint8_t> data) override { inner_.read(address, data); }
  void write_read(std::uint8_t address, std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) override {
    inner_.write_read(address, tx, rx);
    if (after_read && tx[0] == *after_read && --countdown == 0) clock_.advance_s(stall_s);
  }
  [[nodiscard]] std::string description() const override { return inner_.description(); }

  std::optional<std::uint8_t> after_read, before_write;
  int countdown = 1;
  double stall_s = 0.3;

 private:
  I2cBus& inner_;
  VirtualClock& clock_;
};

// Forwards HID reports to the simulated MCP2221A; once, the host "sleeps" stall_s of (virtual) time: before the
// command `before` reaches the chip, or after a reply to command `after` that showed the engine still busy.
class StallingHid final : public HidDevice {
 public:
  StallingHid(HidDevice& inner, VirtualClock& clock) : inner_(inner), clock_(clock) {}
  void write_report(const HidReport& report) override {
    if (before && report[0] == *before && !stalled) stall();
    inner_.write_report(report);
  }
  bool read_report(HidReport& report, double timeout_s) override {
    const bool got = inner_.read_report(report, timeout_s);
    const bool busy = report[1] != mcp::result_ok ||
                      (report[0] == mcp::cmd_get_i2c_data && report[2] != mcp::state_read_buffer_last &&
                       report[2] != mcp::state_read_buffer_more);
    if (got && after && report[0] == *after && busy && !stalled) stall();
    return got;
  }
  [[nodiscard]] std::string description() const override { return inner_.description(); }

  std::optional<std::uint8_t> before, after;
  double stall_s = 0.3;
  bool stalled = false;

 private:
  void stall() {
    stalled = true;
    clock_.advance_s(stall_s);
  }
  HidDevice& inner_;
  VirtualClock& clock_;
};

}  // namespace

TEST_CASE("MCP2221A on a host descheduled for 300 ms during a 50 ms I2C read: the bytes, not a timeout",
          "[mcp2221][timing][loaded-host]") {
  VirtualClock clock;
  sensors::sim::SimMcp2221Params params;
  params.slow_start_latency_s = 5e-3;  // each transfer waits 5 ms at 0x21 (address not yet out): polls see it busy
  params.slow_start_every = 1;
  sensors::sim::SimMcp2221 device(clock, params);
  auto ram = std::make_unique<test::RamTarget>(0x20);
  ram->memory[0x34] = 0x22;
  device.attach(std::move(ram));
  auto hid = std::make_unique<StallingHid>(device, clock);
  StallingHid& stalling = *hid;
  Mcp2221Bridge bridge(std::move(hid), clock);
  REQUIRE(bridge.timeout_s() == Approx(0.05));
  SECTION("after a poll that found the engine still busy") { stalling.after = mcp::cmd_get_i2c_data; }
  SECTION("before the read command reaches the chip") { stalling.before = mcp::cmd_i2c_read_repeated_start; }
  SECTION("after the chip took the read, before the first poll") { stalling.before = mcp::cmd_get_i2c_data; }
  SECTION("before the register pointer is written") { stalling.before = mcp::cmd_i2c_write_no_stop; }
  CHECK(read_register(bridge, 0x20, 0x34) == 0x22);  // what tried before: "gave 0 of 1 bytes within 50 ms"
  CHECK(stalling.stalled);
}

TEST_CASE("MCP2221A: an engine busy past the deadline after a stall is still a timeout",
          "[mcp2221][timing][loaded-host]") {
  VirtualClock clock;
  sensors::sim::SimMcp2221Params params;
  params.slow_start_latency_s = 0.5;  // every transfer waits 0.5 s at 0x21: far past the 50 ms deadline
  params.slow_start_every = 1;
  sensors::sim::SimMcp2221 device(clock, params);
  device.attach(std::make_unique<test::RamTarget>(0x20));
  auto hid = std::make_unique<StallingHid>(device, clock);
  hid->after = mcp::cmd_i2c_read_repeated_start;  // refused: the register pointer's write has not started
  hid->stall_s = 0.1;
  StallingHid& stalling = *hid;
  Mcp2221Bridge bridge(std::move(hid), clock);
  const double t0 = clock.now_s();
  try {
    (void)read_register(bridge, 0x20, 0x34);
    FAIL("no error");
  } catch (const sensors::I2cError& e) {
    CHECK(e.kind == sensors::I2cError::Kind::timeout);
    CHECK_THAT(e.what(), Catch::Contains("within 50 ms"));
  }
  CHECK(stalling.stalled);
  // The stall, then the deadline counted from the poll after it, and nowhere near the 0.5 s start.
  CHECK(clock.now_s() - t0 < 0.1 + 0.1 + 0.02);
}

TEST_CASE("RM3100 on a host descheduled for 300 ms mid-measurement: a sample, not 'data not ready'",
          "[rm3100][timing][loaded-host]") {
  test::FieldBench b({20, -10, 40});
  StallingBus bus(b.bench.bus(), b.clock);
  Rm3100Driver driver(bus, b.clock);
  driver.initialise();
  SECTION("after the status reply that said not ready") { bus.after_read = r::reg_status; }
  SECTION("before the POLL reaches the chip") { bus.before_write = r::reg_poll; }
  const Sample s = driver.read();
  CHECK(bus.countdown <= 0);  // the stall happened
  CHECK(s.field_uT.x() == Approx(20).margin(0.1));
  CHECK_FALSE(s.flags.stale);
  // A chip that never sets DRDY is still a fault, found within its bound after the stall.
  b.bench.rm3100()->set_fault(sensors::sim::ChipFault::drdy_never, b.clock.now_s());
  bus.countdown = 1;
  const double t0 = b.clock.now_s();
  CHECK_THROWS_WITH(driver.read(), Catch::Contains("DRDY never set"));
  CHECK(b.clock.now_s() - t0 < bus.stall_s + 0.1);
}

TEST_CASE("MMC5983MA with SET/RESET on a host descheduled for 300 ms: a sample, not 'data not ready'",
          "[mmc5983][timing][loaded-host]") {
  test::FieldBench b({20, -10, 40});
  StallingBus bus(b.bench.bus(), b.clock);
  Mmc5983Settings settings;
  settings.bandwidth_hz = 100;
  settings.set_reset = true;
  Mmc5983Driver driver(bus, b.clock, settings);
  driver.initialise();
  SECTION("after the status reply that said not done") { bus.after_read = m::reg_status; }
  SECTION("before the first TM_M reaches the chip (the SET pulse went first)") {
    bus.before_write = m::reg_control0;
    bus.countdown = 2;
  }
  SECTION("before the second TM_M (after RESET) reaches the chip") {
    bus.before_write = m::reg_control0;
    bus.countdown = 4;
  }
  const Sample s = driver.read();
  CHECK(bus.countdown <= 0);
  CHECK(s.field_uT.x() == Approx(20).margin(0.1));
  b.bench.mmc5983()->set_fault(sensors::sim::ChipFault::drdy_never, b.clock.now_s());
  CHECK_THROWS_WITH(driver.read(), Catch::Contains("Meas_M_Done never set"));
}
