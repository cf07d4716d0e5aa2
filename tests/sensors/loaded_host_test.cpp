// SPDX-License-Identifier: MIT
// A loaded host in real time: the process is descheduled for a while between two bus transfers. The chips
// are not late because the host was, so neither driver may report "data not ready" for it.
#include <cstdint>
#include <optional>

#include <catch2/catch.hpp>

#include "sensors/mmc5983_driver.hpp"
#include "sensors/mmc5983_registers.hpp"
#include "sensors/rm3100_driver.hpp"
#include "sensors/rm3100_registers.hpp"
#include "test_support.hpp"

using namespace hh;
using namespace hh::sensors;
namespace m = hh::sensors::mmc5983;
namespace r = hh::sensors::rm3100;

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

}  // namespace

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
