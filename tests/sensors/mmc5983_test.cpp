// SPDX-License-Identifier: MIT
// The MMC5983MA driver against its chip model: identity, reset, write-only control registers, bandwidth and
// timing, 18-bit decode at ±full scale, SET/RESET arithmetic with a known offset, offset drift with
// temperature, the temperature channel, continuous mode, self-test, noise by bandwidth, and faults.
#include <cmath>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "sensors/mmc5983_driver.hpp"
#include "sensors/rm3100_driver.hpp"
#include "sensors/sample_json.hpp"
#include "sensors/sim/sim_bench.hpp"
#include "test_support.hpp"

using namespace hh;
using namespace hh::sensors;
namespace m = hh::sensors::mmc5983;

namespace {

struct Bench : test::FieldBench {
  explicit Bench(const Eigen::Vector3d& field_uT = {30, -12.5, 0.7},
                 const sim::SensorSimConfig& config = test::ideal_config())
      : FieldBench(field_uT, config) {}
};

Mmc5983Settings with_bw(int bw, bool set_reset = false) {
  Mmc5983Settings s;
  s.bandwidth_hz = bw;
  s.set_reset = set_reset;
  return s;
}

std::int32_t code(double offset_counts, double field_uT, int polarity) {
  return static_cast<std::int32_t>(std::round(m::null_code + offset_counts + polarity * m::counts_per_uT * field_uT));
}

}  // namespace

TEST_CASE("MMC5983MA 18-bit decode and figures", "[mmc5983]") {
  // X = 0x3FFFF (all ones), Y = 0x20000 (null), Z = 0x00001.
  const std::array<std::uint8_t, 7> regs{0xFF, 0xFF, 0x80, 0x00, 0x00, 0x00, 0b11000100};
  CHECK(m::decode_18bit(regs, 0) == 262143);
  CHECK(m::decode_18bit(regs, 1) == 131072);
  CHECK(m::decode_18bit(regs, 2) == 1);
  CHECK(m::measurement_time_s(*m::bandwidth_bits(100)) == 8e-3);
  CHECK(m::measurement_time_s(*m::bandwidth_bits(800)) == 0.5e-3);
  CHECK(m::temperature_C(128) == Approx(25.392).epsilon(1e-4));
  CHECK(m::cm_freq_bits(1000) == 7);
  CHECK_FALSE(m::bandwidth_bits(300));
}

TEST_CASE("MMC5983MA identity, reset and write-only control registers", "[mmc5983]") {
  Bench b;
  Mmc5983Driver driver(b.bench.bus(), b.clock);
  driver.initialise();
  CHECK(read_register(b.bench.bus(), 0x30, m::reg_product_id) == 0x30);
  write_register(b.bench.bus(), 0x30, m::reg_control1, 0x02);
  CHECK(read_register(b.bench.bus(), 0x30, m::reg_control1) == 0x00);  // reads back nothing
  // During the 10 ms of a software reset the chip does not answer.
  write_register(b.bench.bus(), 0x30, m::reg_control1, m::ctrl1_sw_rst);
  CHECK_THROWS_AS(read_register(b.bench.bus(), 0x30, m::reg_status), I2cError);
  b.clock.advance_s(m::software_reset_time_s);
  CHECK((read_register(b.bench.bus(), 0x30, m::reg_status) & m::status_otp_read_done) != 0);

  VirtualClock clock;
  sim::SimMcp2221 device(clock, test::sim_params(0.0, "T", false));
  device.attach(std::make_unique<test::RamTarget>(0x30));
  Mcp2221Bridge bus(std::make_unique<test::HidRef>(device), clock);
  Mmc5983Driver wrong(bus, clock);
  CHECK_THROWS_WITH(wrong.initialise(), Catch::Contains("product ID reads 0x00, expected 0x30"));
  CHECK_THROWS_AS(Mmc5983Driver(bus, clock, with_bw(300)), InputError);
  Mmc5983Settings address;
  address.address = 0x31;
  CHECK_THROWS_AS(Mmc5983Driver(bus, clock, address), InputError);
  Mmc5983Settings sr_cont;
  sr_cont.set_reset = true;
  sr_cont.continuous_frequency_hz = 10;
  CHECK_THROWS_AS(Mmc5983Driver(bus, clock, sr_cont), InputError);
  Mmc5983Settings too_fast;
  too_fast.continuous_frequency_hz = 200;  // needs BW ≥ 200 Hz
  CHECK_THROWS_AS(Mmc5983Driver(bus, clock, too_fast), InputError);
}

TEST_CASE("MMC5983MA decode at ±full scale", "[mmc5983]") {
  Bench b({799.0, -799.0, 0.0});
  Mmc5983Driver driver(b.bench.bus(), b.clock);
  driver.initialise();
  Sample s = driver.read();
  CHECK(s.raw_counts == std::array<std::int32_t, 3>{261980, 131072 - 130908, 131072});
  CHECK(s.field_uT.x() == Approx(130908 / 163.84));
  CHECK(s.field_uT.y() == Approx(-130908 / 163.84));
  CHECK(s.field_uT.z() == 0.0);
  CHECK_FALSE(s.flags.saturated);
  b.field = {800.0, -800.0, 0.0};  // 131072 ± 131072: the codes clip at 262143 and 0
  s = driver.read();
  CHECK(s.raw_counts[0] == 262143);
  CHECK(s.raw_counts[1] == 0);
  CHECK(s.flags.saturated);
}

TEST_CASE("MMC5983MA data-ready timing follows the bandwidth", "[mmc5983][timing]") {
  Bench b;
  for (int bw : {100, 200, 400, 800}) {
    Mmc5983Driver driver(b.bench.bus(), b.clock, with_bw(bw));
    driver.initialise();
    const double t = m::measurement_time_s(*m::bandwidth_bits(bw));
    CHECK(driver.measurement_time_s() == t);
    const double t0 = b.clock.now_s();
    driver.start_measurement();
    CHECK_FALSE(driver.data_ready());
    CHECK(driver.next_poll_time_s() == Approx(t0 + t));
    b.clock.advance_s(driver.next_poll_time_s() - b.clock.now_s());
    CHECK(driver.data_ready());
    const Sample s = driver.read_result();
    CHECK(s.t_s == Approx(t0 + t / 2));
    CHECK(std::get<Mmc5983Settings>(s.settings).bandwidth_hz == bw);
  }
}

TEST_CASE("MMC5983MA model: Meas_M_Done exactly at the measurement time", "[mmc5983][timing]") {
  VirtualClock clock;
  sim::Mmc5983Model chip(clock, sim::fixed_field({1, 2, 3}), test::ideal_config().mmc5983.value());
  auto status = [&] {
    std::array<std::uint8_t, 1> v{};
    REQUIRE(chip.acknowledge_address());
    chip.receive(std::array<std::uint8_t, 1>{m::reg_status});
    chip.transmit(v);
    return v[0];
  };
  for (int bw : {100, 800}) {
    chip.receive(std::array<std::uint8_t, 2>{m::reg_control1, *m::bandwidth_bits(bw)});
    chip.receive(std::array<std::uint8_t, 2>{m::reg_control0, m::ctrl0_tm_m});
    const double t = m::measurement_time_s(*m::bandwidth_bits(bw));
    clock.advance_s(t - 1e-7);
    CHECK((status() & m::status_meas_m_done) == 0);
    clock.advance_s(2e-7);
    CHECK((status() & m::status_meas_m_done) != 0);
    // Write 1 to clear.
    chip.receive(std::array<std::uint8_t, 2>{m::reg_status, m::status_meas_m_done});
    CHECK((status() & m::status_meas_m_done) == 0);
  }
}

TEST_CASE("MMC5983MA SET/RESET arithmetic removes a known offset", "[mmc5983][set-reset]") {
  sim::SensorSimConfig config = test::ideal_config();
  config.mmc5983->bridge_offset_counts = {500.0, -250.0, 1000.0};
  const Eigen::Vector3d field(30.0, -12.5, 0.7);
  Bench b(field, config);
  Mmc5983Driver pairs(b.bench.bus(), b.clock, with_bw(100, true));
  pairs.initialise();
  const double t0 = b.clock.now_s();
  const Sample s = pairs.read();
  const Eigen::Vector3d offset = config.mmc5983->bridge_offset_counts;
  for (int a = 0; a < 3; ++a) {
    const auto i = static_cast<std::size_t>(a);
    const std::int32_t set = code(offset[a], field[a], +1);
    const std::int32_t reset = code(offset[a], field[a], -1);
    CHECK((*s.raw_set_counts)[i] == set);
    CHECK((*s.raw_reset_counts)[i] == reset);
    CHECK(s.raw_counts[i] == set - reset);
    CHECK(s.field_uT[a] == Approx((set - reset) / 327.68));
    CHECK((*s.bridge_offset_uT)[a] == Approx((0.5 * (set + reset) - 131072) / 163.84));
  }
  // 136487 − 126657 = 9830 counts → 29.99878 µT; the offset is exactly 500 counts.
  CHECK(s.raw_counts[0] == 9830);
  CHECK((*s.bridge_offset_uT)[0] == Approx(500 / 163.84));
  CHECK(s.field_uT.x() == Approx(29.998779).epsilon(1e-7));
  // Two conversions of 8 ms and two 0.5 ms pulses; stamped between the two conversions.
  CHECK(b.clock.now_s() - t0 >= 2 * (8e-3 + 0.5e-3));
  CHECK(pairs.max_rate_hz() == Approx(1 / 17e-3));
  CHECK(s.t_s > t0 + 8e-3);
  CHECK(s.t_s < b.clock.now_s() - 4e-3);
  CHECK(b.bench.mmc5983()->polarity() == -1);  // the pair ended with a RESET

  // One-shot mode keeps the offset in the reading: initialise() leaves the chip SET.
  Mmc5983Driver single(b.bench.bus(), b.clock);
  single.initialise();
  CHECK(b.bench.mmc5983()->polarity() == +1);
  const Sample one = single.read();
  CHECK(one.raw_counts[0] == code(500, 30.0, +1));
  CHECK(one.field_uT.x() == Approx((code(500, 30.0, +1) - 131072) / 163.84));
  CHECK_FALSE(one.raw_set_counts);
}

TEST_CASE("MMC5983MA offset drifts with temperature, SET/RESET pairs cancel the drift", "[mmc5983][set-reset]") {
  sim::SensorSimConfig config = test::ideal_config();
  config.mmc5983->bridge_offset_counts = {100.0, 0, 0};
  config.mmc5983->offset_tempco_counts_per_C = {20.0, 0, 0};
  config.mmc5983->temperature_drift_C_per_h = 36.0;  // +1 °C every 100 s
  Bench b({10.0, 0, 0}, config);
  Mmc5983Driver single(b.bench.bus(), b.clock);
  Mmc5983Driver pairs(b.bench.bus(), b.clock, with_bw(100, true));
  single.initialise();
  const double before_single = single.read().field_uT.x();
  pairs.initialise();
  const Sample before_pair = pairs.read();
  b.clock.advance_s(500.0);  // +5 °C: +100 counts of offset
  single.initialise();
  const double after_single = single.read().field_uT.x();
  pairs.initialise();
  const Sample after_pair = pairs.read();
  CHECK(after_single - before_single == Approx(100 / 163.84).margin(1.5 / 163.84));
  CHECK(after_pair.field_uT.x() == Approx(before_pair.field_uT.x()).margin(1 / 327.68));
  CHECK((*after_pair.bridge_offset_uT)[0] - (*before_pair.bridge_offset_uT)[0] ==
        Approx(100 / 163.84).margin(1 / 163.84));
  const sim::ChipTruth truth = b.bench.mmc5983()->truth();
  CHECK(*truth.temperature_C == Approx(30.0).margin(0.01));
  CHECK((*truth.bridge_offset_uT)[0] == Approx(200 / 163.84).margin(0.01));
}

TEST_CASE("MMC5983MA temperature channel", "[mmc5983]") {
  sim::SensorSimConfig config = test::ideal_config();
  config.mmc5983->temperature_C = 25.0;
  Bench b({0, 0, 0}, config);
  Mmc5983Driver driver(b.bench.bus(), b.clock);
  driver.initialise();
  // 25 °C → code round(100·255/200) = 128 → −75 + 128·200/255 = 25.39 °C (0.78 °C steps).
  CHECK(driver.read_temperature_C() == Approx(-75.0 + 128 * 200.0 / 255.0));
}

TEST_CASE("MMC5983MA continuous mode at the set frequency", "[mmc5983][timing]") {
  Bench b;
  Mmc5983Settings s;
  s.continuous_frequency_hz = 50;
  Mmc5983Driver driver(b.bench.bus(), b.clock, s);
  driver.initialise();
  std::vector<double> times;
  for (int i = 0; i < 10; ++i) {
    const Sample x = driver.read();
    // Noise-free chips repeat bit for bit, so only `frozen` may be set here.
    CHECK_FALSE(x.flags.stale);
    CHECK_FALSE(x.flags.saturated);
    CHECK(x.raw_counts[0] == code(0, 30.0, +1));
    times.push_back(x.t_s);
  }
  for (std::size_t i = 2; i < times.size(); ++i) CHECK(times[i] - times[i - 1] == Approx(0.02).margin(1.5e-3));
}

TEST_CASE("MMC5983MA self-test", "[mmc5983][selftest]") {
  Bench b({20, 5, -40});
  Mmc5983Driver driver(b.bench.bus(), b.clock, with_bw(200));
  driver.initialise();
  const SelfTestResult ok = driver.self_test();
  CHECK(ok.passed);
  CHECK(ok.lines[0] == "product ID 0x30 (expected 0x30): ok");
  // The settings in force are restored.
  const Sample after = driver.read();
  CHECK(std::get<Mmc5983Settings>(after.settings).bandwidth_hz == 200);
  CHECK_FALSE(after.raw_set_counts);

  sim::SensorSimConfig config = test::ideal_config();
  config.mmc5983->bridge_offset_counts = {20000.0, 0, 0};  // 122 µT: an overheated board
  Bench bad({20, 5, -40}, config);
  Mmc5983Driver broken(bad.bench.bus(), bad.clock);
  broken.initialise();
  const SelfTestResult r = broken.self_test();
  CHECK_FALSE(r.passed);
  CHECK_THAT(r.lines[2], Catch::Contains("FAILED"));
}

TEST_CASE("MMC5983MA with a stuck Meas_T_Done: the self-test reports the temperature unavailable and goes on",
          "[mmc5983][selftest][faults]") {
  Bench b({20, 5, -40});
  b.bench.mmc5983()->set_fault(sim::ChipFault::temperature_stuck, 0);
  Mmc5983Driver driver(b.bench.bus(), b.clock);
  driver.initialise();
  CHECK_THROWS_AS(driver.read_temperature_C(), TemperatureUnavailable);
  const SelfTestResult r = driver.self_test();
  CHECK(r.passed);  // identity, reset and offset are fine; the temperature is a warning
  REQUIRE(r.lines.size() == 5);
  CHECK_THAT(r.lines[4], Catch::StartsWith("temperature unavailable: Meas_T_Done never set"));
  // The magnetic channel goes on working.
  const Sample x = driver.read();
  CHECK(x.field_uT.x() == Approx(20).margin(0.05));
}

TEST_CASE("MMC5983MA noise by bandwidth", "[mmc5983][physics]") {
  sim::SensorSimConfig config = test::ideal_config();
  config.mmc5983 = sim::default_mmc5983_params();
  Bench b({15.0, 25.0, -35.0}, config);
  for (int bw : {100, 400}) {
    Mmc5983Driver driver(b.bench.bus(), b.clock, with_bw(bw));
    driver.initialise();
    const int n = 2000;
    const auto [mean, sd] = test::field_stats(driver, n);
    const double sigma = 0.040 * std::sqrt(bw / 100.0);
    const double lsb = 1 / 163.84;
    const double expected = std::sqrt(sigma * sigma + lsb * lsb / 12);
    const sim::ChipTruth truth = b.bench.mmc5983()->truth();
    CHECK(truth.noise_uT_rms.x() == Approx(sigma));
    const Eigen::Vector3d truth_mean = truth.K * b.field + truth.b_uT + *truth.bridge_offset_uT;
    for (int a = 0; a < 3; ++a) {
      CHECK(sd[a] == Approx(expected).epsilon(4 / std::sqrt(2.0 * n)));
      CHECK(mean[a] == Approx(truth_mean[a]).margin(4 * expected / std::sqrt(n) + lsb));
    }
  }
}

TEST_CASE("MMC5983MA faults", "[mmc5983][faults]") {
  Bench b;
  Mmc5983Driver driver(b.bench.bus(), b.clock, with_bw(100, true));
  driver.initialise();
  auto* chip = b.bench.mmc5983();
  SECTION("NACK") {
    chip->set_fault(sim::ChipFault::nack, b.clock.now_s());
    CHECK_THROWS_AS(driver.read(), I2cError);
  }
  SECTION("data ready never set") {
    chip->set_fault(sim::ChipFault::drdy_never, b.clock.now_s());
    CHECK_THROWS_WITH(driver.read(), Catch::Contains("Meas_M_Done never set"));
  }
  SECTION("frozen output: SET and RESET readings stop differing") {
    chip->set_fault(sim::ChipFault::frozen, b.clock.now_s());
    std::vector<Sample> samples;
    for (int i = 0; i < 5; ++i) samples.push_back(driver.read());
    CHECK(samples[1].raw_counts == std::array<std::int32_t, 3>{0, 0, 0});  // M_set == M_reset
    CHECK(samples[3].identical_run == 8);                                  // two conversions per pair
    CHECK(samples[3].flags.frozen);
  }
  SECTION("saturation") {
    chip->set_fault(sim::ChipFault::saturation, b.clock.now_s());
    CHECK(driver.read().flags.saturated);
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
}

TEST_CASE("Both chips interleaved on one bridge with the split-phase calls", "[rm3100][mmc5983][timing]") {
  Bench b({12.0, -30.0, 45.0});
  Mmc5983Driver mmc(b.bench.bus(), b.clock, with_bw(100, true));
  Rm3100Driver rm(b.bench.bus(), b.clock);
  mmc.initialise();
  rm.initialise();
  std::vector<Sample> rm_samples, mmc_samples;
  const double t_end = b.clock.now_s() + 0.5;
  rm.start_measurement();
  mmc.start_measurement();
  while (b.clock.now_s() < t_end) {
    if (rm.data_ready()) {
      rm_samples.push_back(rm.read_result());
      rm.start_measurement();
    }
    if (mmc.data_ready()) {
      mmc_samples.push_back(mmc.read_result());
      mmc.start_measurement();
    }
    b.clock.sleep_s(std::max(0.0, std::min(rm.next_poll_time_s(), mmc.next_poll_time_s()) - b.clock.now_s()));
  }
  // With no USB latency each chip runs near its own maximum although they share the bus (run one after
  // the other, the RM3100 would get under 30 % of it).
  CHECK(rm_samples.size() >= static_cast<std::size_t>(0.5 * rm.max_rate_hz() * 0.7));
  CHECK(mmc_samples.size() >= static_cast<std::size_t>(0.5 * mmc.max_rate_hz() * 0.7));
  for (const auto& s : rm_samples) CHECK(s.field_uT.isApprox(Eigen::Vector3d(12.0, -30.0, 45.0), 1e-3));
  for (const auto& s : mmc_samples) CHECK(s.field_uT.isApprox(Eigen::Vector3d(12.0, -30.0, 45.0), 1e-4));
}

TEST_CASE("Samples serialise with counts, µT, time, flags and the settings in force", "[sample][json]") {
  Bench b({30, -12.5, 0.7});
  Mmc5983Driver driver(b.bench.bus(), b.clock, with_bw(200, true));
  driver.initialise();
  const Sample s = driver.read();
  const nlohmann::json j = s;
  CHECK(j["sensor"] == "mmc5983");
  CHECK(j["t_s"].get<double>() == s.t_s);
  CHECK(j["field_uT"][0].get<double>() == s.field_uT.x());
  CHECK(j["raw_counts"][0].get<std::int32_t>() == s.raw_counts[0]);
  CHECK(j["raw_set_counts"][1].get<std::int32_t>() == (*s.raw_set_counts)[1]);
  CHECK(j["flags"] == nlohmann::json({{"saturated", false}, {"stale", false}, {"frozen", false}}));
  CHECK(j["settings"] == nlohmann::json({{"sensor", "mmc5983"},
                                         {"address", 0x30},
                                         {"bandwidth_hz", 200},
                                         {"set_reset", true},
                                         {"continuous_frequency_hz", 0}}));
  SampleFlags f;
  f.saturated = true;
  f.frozen = true;
  CHECK(f.to_string() == "saturated,frozen");
  CHECK(f.bits() == 5);
  CHECK(describe(SensorSettings{Rm3100Settings{}}) == "cycle count 200, single");
  Rm3100Settings mixed;
  mixed.cycle_count = {100, 200, 400};
  const nlohmann::json r = SensorSettings{mixed};
  CHECK(r["cycle_count"] == nlohmann::json({100, 200, 400}));
  CHECK(r["mode"] == "single");
}

TEST_CASE("the conversion text states each chip's own gain and null code", "[sensors]") {
  // RM3100 at cycle count 200: 75 counts/µT (the datasheet's table); MMC5983MA: 16384 counts/G, null 2^17.
  CHECK(conversion_text(SensorSettings{Rm3100Settings{}}) == "x,y,z = raw / 75 counts/µT (gain at cycle count 200)");
  Mmc5983Settings m;
  CHECK(conversion_text(SensorSettings{m}) ==
        "raw = 18-bit code; x,y,z = (raw - 131072) / 163.84 (bridge offset included)");
  m.set_reset = true;
  CHECK(conversion_text(SensorSettings{m}) ==
        "raw = M_set - M_reset (18-bit codes); x,y,z = raw / 327.68 (bridge offset removed)");
}
