// SPDX-License-Identifier: MIT
// The RM3100 driver against its chip model behind the simulated MCP2221A: identity, settings, decode at
// ±full scale and sign extension, gain by cycle count, data-ready timing, continuous mode, BIST, physics
// and noise figures, and every fault.
#include <cmath>

#include <catch2/catch.hpp>

#include "sensors/rm3100_driver.hpp"
#include "sensors/sim/sim_bench.hpp"
#include "test_support.hpp"

using namespace hh;
using namespace hh::sensors;
namespace r = hh::sensors::rm3100;

namespace {

struct Bench : test::FieldBench {
  explicit Bench(const Eigen::Vector3d& field_uT = {10, -20, 30},
                 const sim::SensorSimConfig& config = test::ideal_config())
      : FieldBench(field_uT, config) {}
};

Rm3100Settings cc(std::uint16_t c) {
  Rm3100Settings s;
  s.cycle_count = {c, c, c};
  return s;
}

}  // namespace

TEST_CASE("RM3100 register figures", "[rm3100]") {
  CHECK(r::gain_counts_per_uT(50) == 20.0);
  CHECK(r::gain_counts_per_uT(100) == 38.0);
  CHECK(r::gain_counts_per_uT(200) == 75.0);
  CHECK(r::gain_counts_per_uT(300) == 113.0);
  CHECK(r::gain_counts_per_uT(400) == 150.0);
  CHECK(r::gain_counts_per_uT(150) == 56.5);
  CHECK(r::gain_counts_per_uT(30) == Approx(12.8));  // the 50–100 slope extended
  CHECK(r::axis_conversion_time_s(200) == Approx(1.0 / 440));
  CHECK(3 * r::axis_conversion_time_s(200) == Approx(1.0 / 146.67).epsilon(1e-3));
  CHECK(r::tmrc_period_s(0x92) == Approx(1.0 / 600));
  CHECK(r::tmrc_period_s(0x96) == Approx(16.0 / 600));
  CHECK(r::tmrc_period_s(0x9F) == Approx(8192.0 / 600));
  CHECK(r::full_scale_counts(200) == 60000);
}

TEST_CASE("RM3100 24-bit decode sign-extends", "[rm3100]") {
  CHECK(r::decode_24bit(0x00, 0x00, 0x00) == 0);
  CHECK(r::decode_24bit(0x00, 0x01, 0x00) == 256);
  CHECK(r::decode_24bit(0xFF, 0xFF, 0xFF) == -1);
  CHECK(r::decode_24bit(0x80, 0x00, 0x00) == -8388608);
  CHECK(r::decode_24bit(0x7F, 0xFF, 0xFF) == 8388607);
  CHECK(r::decode_24bit(0xFF, 0x15, 0xA0) == -60000);
}

TEST_CASE("RM3100 identity: REVID, NACK, and a chip that is not an RM3100", "[rm3100]") {
  Bench b;
  Rm3100Driver driver(b.bench.bus(), b.clock);
  CHECK_NOTHROW(driver.initialise());
  Rm3100Settings other;
  other.address = 0x21;  // nothing there
  Rm3100Driver absent(b.bench.bus(), b.clock, other);
  try {
    absent.initialise();
    FAIL("no error");
  } catch (const I2cError& e) {
    CHECK(e.kind == I2cError::Kind::nack);
  }
  // A different chip at 0x20 answers 0x00 at 0x36.
  VirtualClock clock;
  sim::SimMcp2221 device(clock, test::sim_params(0.0, "T", false));
  device.attach(std::make_unique<test::RamTarget>(0x20));
  Mcp2221Bridge bus(std::make_unique<test::HidRef>(device), clock);
  Rm3100Driver wrong(bus, clock);
  CHECK_THROWS_WITH(wrong.initialise(), Catch::Contains("REVID reads 0x00, expected 0x22"));
  CHECK_THROWS_AS(Rm3100Driver(bus, clock, cc(20)), InputError);
  CHECK_THROWS_AS(Rm3100Driver(bus, clock, cc(500)), InputError);
  Rm3100Settings bad_address;
  bad_address.address = 0x30;
  CHECK_THROWS_AS(Rm3100Driver(bus, clock, bad_address), InputError);
}

TEST_CASE("RM3100 cycle counts are written, read back, and set the gain", "[rm3100]") {
  Bench b({10, -20, 30});
  for (std::uint16_t c : {std::uint16_t{50}, std::uint16_t{100}, std::uint16_t{200}, std::uint16_t{400}}) {
    Rm3100Driver driver(b.bench.bus(), b.clock, cc(c));
    driver.initialise();
    std::array<std::uint8_t, 6> regs{};
    read_registers(b.bench.bus(), 0x20, r::reg_ccx, regs);
    CHECK(((regs[0] << 8) | regs[1]) == c);
    CHECK(((regs[4] << 8) | regs[5]) == c);
    const Sample s = driver.read();
    const double g = r::gain_counts_per_uT(c);
    CHECK(s.raw_counts[0] == std::lround(10 * g));
    CHECK(s.raw_counts[1] == std::lround(-20 * g));
    CHECK(s.raw_counts[2] == std::lround(30 * g));
    CHECK(s.field_uT.x() == Approx(static_cast<double>(std::lround(10 * g)) / g));
    CHECK(std::get<Rm3100Settings>(s.settings).cycle_count[0] == c);
  }
  // Per-axis counts.
  Rm3100Settings mixed;
  mixed.cycle_count = {100, 200, 400};
  Rm3100Driver driver(b.bench.bus(), b.clock, mixed);
  driver.initialise();
  const Sample s = driver.read();
  CHECK(s.raw_counts == std::array<std::int32_t, 3>{380, -1500, 4500});
  CHECK(driver.conversion_time_s() == Approx(700.0 / 88000));
}

TEST_CASE("RM3100 decode at ±full scale, saturation and sign extension", "[rm3100]") {
  Bench b;
  Rm3100Driver driver(b.bench.bus(), b.clock);
  driver.initialise();
  b.field = {799.0, -799.0, 0.5};
  Sample s = driver.read();
  CHECK(s.raw_counts == std::array<std::int32_t, 3>{59925, -59925, 38});  // 0.5 × 75 = 37.5 rounds away
  CHECK(s.field_uT.x() == Approx(799.0));
  CHECK(s.field_uT.y() == Approx(-799.0));
  CHECK_FALSE(s.flags.saturated);
  b.field = {800.0, 0, 0};
  s = driver.read();
  CHECK(s.raw_counts[0] == 60000);
  CHECK(s.flags.saturated);
  CHECK_FALSE(s.flags.good());
  b.field = {0, -5000.0, 0};  // far beyond: the model clips at the rail, the driver flags it
  s = driver.read();
  CHECK(s.raw_counts[1] == -60000);
  CHECK(s.flags.saturated);
  b.field = {-0.01, 0, 0};  // −0.75 counts → −1 → 0xFFFFFF on the wire
  s = driver.read();
  CHECK(s.raw_counts[0] == -1);
  CHECK(s.field_uT.x() == Approx(-1.0 / 75));
  std::array<std::uint8_t, 3> wire{};
  read_registers(b.bench.bus(), 0x20, r::reg_mx, wire);
  CHECK(wire == std::array<std::uint8_t, 3>{0xFF, 0xFF, 0xFF});
}

TEST_CASE("RM3100 data-ready timing: no data before the conversion time", "[rm3100][timing]") {
  // The chip model itself, register by register, at exact virtual times.
  VirtualClock clock;
  sim::Rm3100Model chip(clock, sim::fixed_field({10, -20, 30}), test::ideal_config().rm3100.value());
  auto reg = [&](std::uint8_t r_) {
    std::array<std::uint8_t, 1> v{};
    REQUIRE(chip.acknowledge_address());
    chip.receive(std::array<std::uint8_t, 1>{r_});
    chip.transmit(v);
    return v[0];
  };
  const double conversion = 3.0 / 440;  // three axes at cycle count 200
  REQUIRE(chip.acknowledge_address());
  chip.receive(std::array<std::uint8_t, 2>{r::reg_poll, r::poll_xyz});
  clock.advance_s(conversion - 1e-7);
  CHECK((reg(r::reg_status) & r::status_drdy) == 0);
  CHECK(chip.conversions() == 0);
  clock.advance_s(2e-7);
  CHECK((reg(r::reg_status) & r::status_drdy) != 0);
  CHECK(chip.conversions() == 1);
  // Reading the results clears DRDY (HSHAKE DRC1); reading them again while DRDY is low sets NACK2.
  std::array<std::uint8_t, 9> results{};
  chip.receive(std::array<std::uint8_t, 1>{r::reg_mx});
  chip.transmit(results);
  CHECK(r::decode_24bit(results[0], results[1], results[2]) == 750);
  CHECK((reg(r::reg_status) & r::status_drdy) == 0);
  chip.receive(std::array<std::uint8_t, 1>{r::reg_mx});
  chip.transmit(results);
  CHECK((reg(r::reg_hshake) & r::hshake_nack2) != 0);
  // Any register write clears DRDY too (DRC0).
  chip.receive(std::array<std::uint8_t, 2>{r::reg_poll, r::poll_xyz});
  clock.advance_s(conversion);
  CHECK((reg(r::reg_status) & r::status_drdy) != 0);
  chip.receive(std::array<std::uint8_t, 2>{r::reg_bist, 0x00});
  CHECK((reg(r::reg_status) & r::status_drdy) == 0);

  // The driver does not touch the bus before the nominal time, and stamps the middle of the conversion.
  Bench b;
  Rm3100Driver driver(b.bench.bus(), b.clock);
  driver.initialise();
  const double start_before = b.clock.now_s();
  driver.start_measurement();
  const auto after_start = b.bench.bus().reports_exchanged();
  CHECK_FALSE(driver.data_ready());
  CHECK(b.bench.bus().reports_exchanged() == after_start);
  b.clock.advance_s(driver.next_poll_time_s() - b.clock.now_s());
  CHECK(driver.data_ready());
  const Sample s = driver.read_result();
  CHECK(driver.next_poll_time_s() == Approx(start_before + conversion));
  CHECK(s.t_s == Approx(start_before + conversion / 2));
  CHECK(s.flags.good());
}

TEST_CASE("RM3100 reads as fast as its conversions allow, and a read before ready is stale", "[rm3100][timing]") {
  Bench b;
  Rm3100Driver driver(b.bench.bus(), b.clock);
  driver.initialise();
  CHECK(driver.max_rate_hz() == Approx(440.0 / 3));
  const double t0 = b.clock.now_s();
  for (int i = 0; i < 20; ++i) (void)driver.read();
  // With no USB latency only the conversions (plus poll granularity) take time.
  const double per_sample = (b.clock.now_s() - t0) / 20;
  CHECK(per_sample >= 3.0 / 440);
  CHECK(per_sample < 1.2 * 3.0 / 440);
  driver.start_measurement();
  const Sample early = driver.read_result();
  CHECK(early.flags.stale);
}

TEST_CASE("RM3100 continuous mode runs at the TMRC rate, limited by the cycle counts", "[rm3100][timing]") {
  Bench b;
  Rm3100Settings s;
  s.continuous = true;
  s.tmrc = 0x95;  // 13.3 ms, slower than the 6.8 ms conversion
  Rm3100Driver driver(b.bench.bus(), b.clock, s);
  driver.initialise();
  CHECK(read_register(b.bench.bus(), 0x20, r::reg_tmrc) == 0x95);
  CHECK(driver.measurement_time_s() == Approx(8.0 / 600));
  std::vector<double> times;
  for (int i = 0; i < 12; ++i) {
    const Sample x = driver.read();
    // Noise-free chips repeat bit for bit, so only `frozen` may be set here.
    CHECK_FALSE(x.flags.stale);
    CHECK_FALSE(x.flags.saturated);
    CHECK(x.raw_counts[0] == 750);
    times.push_back(x.t_s);
  }
  for (std::size_t i = 2; i < times.size(); ++i) CHECK(times[i] - times[i - 1] == Approx(8.0 / 600).margin(1.5e-3));
  // POLL is ignored while CMM runs, and HSHAKE says so.
  write_register(b.bench.bus(), 0x20, r::reg_poll, r::poll_xyz);
  CHECK((read_register(b.bench.bus(), 0x20, r::reg_hshake) & r::hshake_nack1) != 0);

  Rm3100Settings fast;
  fast.continuous = true;
  fast.tmrc = 0x92;  // 600 Hz asked, but three axes at cycle count 200 take 6.8 ms
  Rm3100Driver limited(b.bench.bus(), b.clock, fast);
  limited.initialise();
  CHECK(limited.max_rate_hz() == Approx(440.0 / 3));
  const Sample a = limited.read();
  const Sample c = limited.read();
  CHECK(c.t_s - a.t_s >= 3.0 / 440 - 1e-9);
}

TEST_CASE("RM3100 built-in self-test", "[rm3100][selftest]") {
  Bench b;
  Rm3100Driver driver(b.bench.bus(), b.clock);
  driver.initialise();
  const SelfTestResult ok = driver.self_test();
  CHECK(ok.passed);
  REQUIRE(ok.lines.size() == 5);
  CHECK(ok.lines[0] == "REVID 0x22 (expected 0x22): ok");
  CHECK(ok.lines[1] == "BIST X LR oscillator: ok");
  CHECK((read_register(b.bench.bus(), 0x20, r::reg_bist) & r::bist_ste) == 0);  // STE cleared afterwards
  b.bench.rm3100()->set_fault(sim::ChipFault::bist_fail, 0);
  const SelfTestResult bad = driver.self_test();
  CHECK_FALSE(bad.passed);
  CHECK(bad.lines[2] == "BIST Y LR oscillator: FAILED");
}

TEST_CASE("RM3100 faults", "[rm3100][faults]") {
  Bench b;
  Rm3100Driver driver(b.bench.bus(), b.clock);
  driver.initialise();
  auto* chip = b.bench.rm3100();
  SECTION("NACK") {
    chip->set_fault(sim::ChipFault::nack, b.clock.now_s());
    try {
      (void)driver.read();
      FAIL("no error");
    } catch (const I2cError& e) {
      CHECK(e.kind == I2cError::Kind::nack);
    }
  }
  SECTION("data ready never set") {
    chip->set_fault(sim::ChipFault::drdy_never, b.clock.now_s());
    const double t0 = b.clock.now_s();
    CHECK_THROWS_WITH(driver.read(), Catch::Contains("data not ready") && Catch::Contains("DRDY never set"));
    CHECK(b.clock.now_s() - t0 < 0.1);  // 4 conversions + 20 ms, not forever
  }
  SECTION("frozen output is flagged once it repeats 8 times") {
    (void)driver.read();
    chip->set_fault(sim::ChipFault::frozen, b.clock.now_s());
    b.field = {11, -21, 31};  // the field changes, the registers do not
    std::vector<Sample> samples;
    for (int i = 0; i < 9; ++i) samples.push_back(driver.read());
    CHECK(samples[0].identical_run == 2);
    CHECK_FALSE(samples[5].flags.frozen);
    CHECK(samples[6].identical_run == 8);
    CHECK(samples[6].flags.frozen);
    CHECK(samples[8].flags.frozen);
  }
  SECTION("saturation") {
    chip->set_fault(sim::ChipFault::saturation, b.clock.now_s());
    const Sample s = driver.read();
    CHECK(s.flags.saturated);
    CHECK(s.raw_counts[0] == 60000);
  }
  SECTION("bus stuck") {
    chip->set_fault(sim::ChipFault::bus_stuck, b.clock.now_s());
    try {
      (void)driver.read();
      FAIL("no error");
    } catch (const I2cError& e) {
      CHECK(e.kind == I2cError::Kind::bus_stuck);
    }
  }
  SECTION("a fault from a later time") {
    chip->set_fault(sim::ChipFault::nack, b.clock.now_s() + 0.05);
    CHECK_NOTHROW(driver.read());
    b.clock.advance_s(0.06);
    CHECK_THROWS_AS(driver.read(), I2cError);
  }
}

TEST_CASE("RM3100 physics: mounting, soft and hard iron, noise at the datasheet figure", "[rm3100][physics]") {
  sim::SensorSimConfig config = test::ideal_config();
  config.rm3100 = sim::default_rm3100_params();  // 15 nT at CC 200, real-looking mounting
  const Eigen::Vector3d field(20.0, -5.0, 40.0);
  Bench b(field, config);
  const sim::ChipTruth truth = b.bench.rm3100()->truth();
  CHECK(truth.noise_uT_rms.x() == Approx(0.015));
  CHECK(truth.K.isApprox(truth.soft_iron * truth.sensor_from_cage));
  CHECK((truth.sensor_from_cage * truth.sensor_from_cage.transpose()).isIdentity(1e-12));
  for (std::uint16_t c : {std::uint16_t{50}, std::uint16_t{200}}) {
    Rm3100Driver driver(b.bench.bus(), b.clock, cc(c));
    driver.initialise();
    const int n = 2000;
    const auto [mean, sd] = test::field_stats(driver, n);
    // Noise 15 nT·sqrt(200/CC) plus quantisation LSB²/12.
    const double sigma = 0.015 * std::sqrt(200.0 / c);
    const double lsb = 1.0 / r::gain_counts_per_uT(c);
    const double expected = std::sqrt(sigma * sigma + lsb * lsb / 12);
    const Eigen::Vector3d truth_mean = truth.K * field + truth.b_uT;
    for (int a = 0; a < 3; ++a) {
      // The standard deviation of a standard deviation estimate is σ/sqrt(2n): 1.6 % here; allow 4σ.
      CHECK(sd[a] == Approx(expected).epsilon(4 / std::sqrt(2.0 * n)));
      CHECK(mean[a] == Approx(truth_mean[a]).margin(4 * expected / std::sqrt(n)));
    }
  }
}
