// SPDX-License-Identifier: MIT
// Linux i2c-dev: the I2C_RDWR messages the bus builds, errno mapping, timeout ticks, bus listing, and the
// RM3100 driver running over it (the ioctl routed to the chip model).
#include <cerrno>
#include <filesystem>
#include <fstream>

#include <catch2/catch.hpp>

#include "run_process.hpp"
#include "sensors/i2c_dev_bus.hpp"
#include "sensors/rm3100_driver.hpp"
#include "sensors/sim/rm3100_model.hpp"
#include "test_support.hpp"

using namespace hh;
using namespace hh::sensors;

namespace {

// Routes I2C_RDWR messages to simulated targets; records what it was asked.
class FakeIo final : public I2cDevIo {
 public:
  struct Message {
    std::uint16_t addr;
    std::uint16_t flags;
    std::vector<std::uint8_t> data;
  };
  int open(const std::string& path) override {
    opened = path;
    if (fail_open_errno) {
      errno = fail_open_errno;
      return -1;
    }
    return 7;
  }
  int close(int fd) override {
    closed = fd;
    if (closed_out) *closed_out = fd;
    return 0;
  }
  int transfer(int fd, std::span<i2c_msg> messages) override {
    CHECK(fd == 7);
    calls.emplace_back();
    for (auto& msg : messages) {
      Message rec{msg.addr, msg.flags, {}};
      sim::I2cTarget* target = nullptr;
      for (auto* t : targets)
        if (t->address() == msg.addr) target = t;
      if (fail_errno || !target || !target->acknowledge_address()) {
        errno = fail_errno ? fail_errno : ENXIO;
        calls.back().push_back(rec);
        return -1;
      }
      if (msg.flags & I2C_M_RD) {
        target->transmit(std::span<std::uint8_t>(msg.buf, msg.len));
      } else {
        target->receive(std::span<const std::uint8_t>(msg.buf, msg.len));
      }
      rec.data.assign(msg.buf, msg.buf + msg.len);
      calls.back().push_back(rec);
    }
    return static_cast<int>(messages.size());
  }
  int set_timeout_10ms(int, int ticks) override {
    timeout_ticks = ticks;
    return 0;
  }
  std::string opened;
  int closed = -1;
  // Where close() is also recorded: the bus owns (and frees) the fake, so a check after the bus is gone reads this.
  int* closed_out = nullptr;
  int fail_open_errno = 0;
  int fail_errno = 0;
  int timeout_ticks = -1;
  std::vector<sim::I2cTarget*> targets;
  std::vector<std::vector<Message>> calls;
};

}  // namespace

TEST_CASE("i2c-dev: a register read is one ioctl with a write and a read message", "[i2c-dev]") {
  auto io = std::make_unique<FakeIo>();
  FakeIo* fake = io.get();
  test::RamTarget ram(0x50);
  ram.memory[0x24] = 0x99;
  ram.memory[0x25] = 0x98;
  fake->targets.push_back(&ram);
  int closed_fd = -1;
  fake->closed_out = &closed_fd;
  {
    I2cDevBus bus("/dev/i2c-7", std::move(io));
    CHECK(fake->opened == "/dev/i2c-7");
    CHECK(fake->timeout_ticks == 10);  // the default 0.1 s in 10 ms ticks
    bus.set_timeout_s(0.001);
    CHECK(fake->timeout_ticks == 1);  // never 0 ("adapter default")
    std::array<std::uint8_t, 2> out{};
    read_registers(bus, 0x50, 0x24, out);
    CHECK(out[0] == 0x99);
    CHECK(out[1] == 0x98);
    REQUIRE(fake->calls.size() == 1);
    REQUIRE(fake->calls[0].size() == 2);
    CHECK(fake->calls[0][0].addr == 0x50);
    CHECK(fake->calls[0][0].flags == 0);
    CHECK(fake->calls[0][0].data == std::vector<std::uint8_t>{0x24});
    CHECK(fake->calls[0][1].addr == 0x50);
    CHECK(fake->calls[0][1].flags == I2C_M_RD);
    write_register(bus, 0x50, 0x01, 0x42);
    REQUIRE(fake->calls.size() == 2);
    REQUIRE(fake->calls[1].size() == 1);
    CHECK(fake->calls[1][0].data == std::vector<std::uint8_t>{0x01, 0x42});
    CHECK(ram.memory[1] == 0x42);
  }
  CHECK(closed_fd == 7);
}

TEST_CASE("i2c-dev: errno becomes the error kind", "[i2c-dev]") {
  auto io = std::make_unique<FakeIo>();
  FakeIo* fake = io.get();
  I2cDevBus bus("/dev/i2c-1", std::move(io));
  try {
    (void)read_register(bus, 0x20, 0x36);
    FAIL("no error");
  } catch (const I2cError& e) {
    CHECK(e.kind == I2cError::Kind::nack);
    CHECK_THAT(e.what(), Catch::Contains("/dev/i2c-1") && Catch::Contains("0x20") && Catch::Contains("no ACK"));
  }
  fake->fail_errno = ETIMEDOUT;
  try {
    write_register(bus, 0x20, 0, 0);
    FAIL("no error");
  } catch (const I2cError& e) {
    CHECK(e.kind == I2cError::Kind::timeout);
  }
  fake->fail_errno = EIO;
  try {
    write_register(bus, 0x20, 0, 0);
    FAIL("no error");
  } catch (const I2cError& e) {
    CHECK(e.kind == I2cError::Kind::transport);
  }
}

TEST_CASE("i2c-dev: a bus that cannot be opened names the path and the reason", "[i2c-dev]") {
  auto io = std::make_unique<FakeIo>();
  io->fail_open_errno = EACCES;
  CHECK_THROWS_WITH(I2cDevBus("/dev/i2c-3", std::move(io)),
                    Catch::Contains("/dev/i2c-3") && Catch::Contains("i2c group"));
  CHECK_THROWS_AS(I2cDevBus("/nonexistent/i2c-99"), HardwareError);  // the real system calls
}

TEST_CASE("i2c-dev: buses are listed in numeric order with their adapter names", "[i2c-dev]") {
  const test::TempDir tmp;
  const std::filesystem::path root = tmp.path();
  std::filesystem::create_directories(root / "dev");
  for (const char* name : {"i2c-10", "i2c-2", "i2c-x", "tty0", "i2c-"}) std::ofstream(root / "dev" / name) << "";
  std::filesystem::create_directories(root / "sys" / "i2c-2");
  std::ofstream(root / "sys" / "i2c-2" / "name") << "bcm2835 (i2c@7e804000)\n";
  const auto buses = list_i2c_dev_buses(root / "dev", root / "sys");
  REQUIRE(buses.size() == 2);
  CHECK(buses[0].path == (root / "dev" / "i2c-2").string());
  CHECK(buses[0].name == "bcm2835 (i2c@7e804000)");
  CHECK(buses[1].path == (root / "dev" / "i2c-10").string());
  CHECK(buses[1].name.empty());
  CHECK(list_i2c_dev_buses(root / "missing", root / "sys").empty());
}

TEST_CASE("i2c-dev: the RM3100 driver reads the chip model through it", "[i2c-dev][rm3100]") {
  VirtualClock clock;
  auto params = test::ideal_config().rm3100.value();
  sim::Rm3100Model chip(clock, sim::fixed_field({10.0, -20.0, 30.0}), params);
  auto io = std::make_unique<FakeIo>();
  io->targets.push_back(&chip);
  I2cDevBus bus("/dev/i2c-1", std::move(io));
  Rm3100Driver driver(bus, clock);
  driver.initialise();
  const Sample s = driver.read();
  CHECK(s.raw_counts == std::array<std::int32_t, 3>{750, -1500, 2250});
  CHECK(s.field_uT.x() == Approx(10.0));
  CHECK(s.flags.good());
}
