// SPDX-License-Identifier: MIT
#include "sensors/mmc5983_driver.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace hh::sensors {
namespace m = mmc5983;

Mmc5983Driver::Mmc5983Driver(I2cBus& bus, Clock& clock, Mmc5983Settings settings, DriverOptions options)
    : Magnetometer(bus, clock, options), settings_(settings) {
  validate(settings_);
  bw_bits_ = *m::bandwidth_bits(settings_.bandwidth_hz);
}

void Mmc5983Driver::validate(const Mmc5983Settings& s) {
  if (s.address != 0x30)
    throw InputError(
        fmt::format("MMC5983MA address {}: the part's address is fixed at 0x30", format_address(s.address)));
  const auto bw = m::bandwidth_bits(s.bandwidth_hz);
  if (!bw)
    throw InputError(fmt::format("MMC5983MA bandwidth {} Hz is not one of 100, 200, 400, 800", s.bandwidth_hz));
  if (s.continuous_frequency_hz != 0) {
    if (!m::cm_freq_bits(s.continuous_frequency_hz))
      throw InputError(
          fmt::format("MMC5983MA continuous frequency {} Hz is not one of 1, 10, 20, 50, 100, "
                      "200, 1000",
                      s.continuous_frequency_hz));
    if (s.set_reset) throw InputError("MMC5983MA SET/RESET pairs need one-shot mode (continuous frequency 0)");
    const double period = 1.0 / s.continuous_frequency_hz;
    if (m::measurement_time_s(*bw) > period)
      throw InputError(
          fmt::format("MMC5983MA continuous {} Hz needs a bandwidth whose measurement fits in "
                      "{:.1f} ms; {} Hz takes {:.1f} ms",
                      s.continuous_frequency_hz, period * 1e3, s.bandwidth_hz, m::measurement_time_s(*bw) * 1e3));
    if ((s.continuous_frequency_hz == 200 && s.bandwidth_hz < 200) ||
        (s.continuous_frequency_hz == 1000 && s.bandwidth_hz < 800))
      throw InputError(fmt::format("MMC5983MA continuous {} Hz needs bandwidth {} Hz", s.continuous_frequency_hz,
                                   s.continuous_frequency_hz == 200 ? 200 : 800));
  }
}

std::string Mmc5983Driver::description() const {
  return fmt::format("MMC5983MA at {} on {}", format_address(settings_.address), bus_.description());
}

double Mmc5983Driver::conversion_time_s() const { return m::measurement_time_s(bw_bits_); }

double Mmc5983Driver::measurement_time_s() const {
  if (settings_.continuous_frequency_hz) return 1.0 / settings_.continuous_frequency_hz;
  if (settings_.set_reset) return 2 * (m::set_reset_settle_s + conversion_time_s());
  return conversion_time_s();
}

double Mmc5983Driver::max_rate_hz() const { return 1.0 / measurement_time_s(); }

void Mmc5983Driver::write_control0(std::uint8_t command_bits) {
  // TM_M, TM_T, SET, RESET and OTP_Read self-clear: only the persistent bits stay in the shadow.
  write_register(bus_, settings_.address, m::reg_control0, static_cast<std::uint8_t>(shadow_[0] | command_bits));
}

void Mmc5983Driver::initialise() {
  const std::uint8_t id = read_register(bus_, settings_.address, m::reg_product_id);
  if (id != m::product_id_expected)
    throw HardwareError(fmt::format("{}: product ID reads 0x{:02X}, expected 0x{:02X}: not an MMC5983MA",
                                    description(), id, m::product_id_expected));
  // The control registers cannot be read back: a software reset is the only way to know their state.
  write_register(bus_, settings_.address, m::reg_control1, m::ctrl1_sw_rst);
  clock_.sleep_s(m::software_reset_time_s + 1e-3);
  shadow_ = {};
  const std::uint8_t status = read_register(bus_, settings_.address, m::reg_status);
  if (!(status & m::status_otp_read_done))
    throw HardwareError(
        fmt::format("{}: OTP_Rd_Done not set after reset (status 0x{:02X}): the chip did not "
                    "load its trim",
                    description(), status));
  shadow_[1] = bw_bits_;
  write_register(bus_, settings_.address, m::reg_control1, shadow_[1]);
  // A SET pulse fixes the sensing polarity (field adds to the null code) for one-shot and continuous modes.
  write_control0(m::ctrl0_set);
  clock_.sleep_s(m::set_reset_settle_s);
  if (settings_.continuous_frequency_hz) {
    shadow_[2] = static_cast<std::uint8_t>(*m::cm_freq_bits(settings_.continuous_frequency_hz) | m::ctrl2_cmm_en);
    write_register(bus_, settings_.address, m::reg_control2, shadow_[2]);
  }
  repeats_.reset();
  phase_ = Phase::idle;
}

void Mmc5983Driver::begin_conversion(Phase phase) {
  conversion_start_s_ = clock_.now_s();
  write_control0(m::ctrl0_tm_m);
  phase_ = phase;
  next_poll_s_ = conversion_start_s_ + conversion_time_s();
  // The chip starts converting when TM_M reaches it: a host descheduled on the way does not make it late.
  deadline_s_ = std::max(deadline_s_, clock_.now_s() + 4 * conversion_time_s() + options_.data_ready_margin_s);
}

void Mmc5983Driver::start_measurement() {
  const double now = clock_.now_s();
  sample_start_s_ = now;
  deadline_s_ = now + 4 * measurement_time_s() + options_.data_ready_margin_s;
  if (settings_.continuous_frequency_hz) {
    phase_ = Phase::measuring;
    conversion_start_s_ = now;
    next_poll_s_ = now;
  } else if (settings_.set_reset) {
    write_control0(m::ctrl0_set);
    phase_ = Phase::set_pulse;
    next_poll_s_ = now + m::set_reset_settle_s;
  } else {
    begin_conversion(Phase::measuring);
  }
}

bool Mmc5983Driver::conversion_done() {
  const double asked = clock_.now_s();
  const std::uint8_t status = read_register(bus_, settings_.address, m::reg_status);
  if (status & m::status_meas_m_done) return true;
  const double after = clock_.now_s();
  // "Not done" is only known for the moment the status was asked for (see Rm3100Driver::data_ready).
  if (asked > deadline_s_) throw_not_ready(after - sample_start_s_, "Meas_M_Done");
  next_poll_s_ = after + std::max(0.1 * conversion_time_s(), 2e-4);
  return false;
}

std::array<std::uint8_t, 7> Mmc5983Driver::read_data_registers() {
  std::array<std::uint8_t, 7> r{};
  read_registers(bus_, settings_.address, m::reg_xout0, r);
  return r;
}

namespace {
std::array<std::int32_t, 3> decode_all(const std::array<std::uint8_t, 7>& r) {
  return {m::decode_18bit(r, 0), m::decode_18bit(r, 1), m::decode_18bit(r, 2)};
}
bool at_rail(const std::array<std::int32_t, 3>& raw) {
  return std::any_of(raw.begin(), raw.end(), [](std::int32_t c) { return c <= 0 || c >= m::max_code; });
}
}  // namespace

bool Mmc5983Driver::data_ready() {
  const double now = clock_.now_s();
  switch (phase_) {
    case Phase::idle:
      throw std::logic_error("Mmc5983Driver::data_ready() before start_measurement()");
    case Phase::done:
      return true;
    case Phase::set_pulse:
    case Phase::reset_pulse:
      if (now < next_poll_s_) return false;
      begin_conversion(phase_ == Phase::set_pulse ? Phase::measuring_set : Phase::measuring_reset);
      return false;
    case Phase::measuring:
      if (now < next_poll_s_) return false;
      if (!conversion_done()) return false;
      phase_ = Phase::done;
      return true;
    case Phase::measuring_set: {
      if (now < next_poll_s_) return false;
      if (!conversion_done()) return false;
      raw_set_ = decode_all(read_data_registers());
      first_mid_s_ = conversion_start_s_ + 0.5 * conversion_time_s();
      (void)repeats_.update(raw_set_);  // runs are counted over conversions, two per pair
      write_control0(m::ctrl0_reset);
      phase_ = Phase::reset_pulse;
      next_poll_s_ = clock_.now_s() + m::set_reset_settle_s;
      return false;
    }
    case Phase::measuring_reset:
      if (now < next_poll_s_) return false;
      if (!conversion_done()) return false;
      raw_reset_ = decode_all(read_data_registers());
      phase_ = Phase::done;
      return true;
  }
  return false;
}

Sample Mmc5983Driver::read_result() {
  Sample s;
  s.sensor = SensorKind::mmc5983;
  s.settings = settings_;
  if (settings_.set_reset) {
    if (phase_ != Phase::done)
      throw std::logic_error("Mmc5983Driver::read_result() before the SET/RESET pair was complete");
    Eigen::Vector3d offset_uT;
    for (std::size_t a = 0; a < 3; ++a) {
      const auto i = static_cast<Eigen::Index>(a);
      s.raw_counts[a] = raw_set_[a] - raw_reset_[a];
      s.field_uT[i] = s.raw_counts[a] / (2.0 * m::counts_per_uT);
      offset_uT[i] = (0.5 * (raw_set_[a] + raw_reset_[a]) - m::null_code) / m::counts_per_uT;
    }
    s.raw_set_counts = raw_set_;
    s.raw_reset_counts = raw_reset_;
    s.bridge_offset_uT = offset_uT;
    s.flags.saturated = at_rail(raw_set_) || at_rail(raw_reset_);
    s.t_s = 0.5 * (first_mid_s_ + conversion_start_s_ + 0.5 * conversion_time_s());
    s.identical_run = repeats_.update(raw_reset_);
  } else {
    s.flags.stale = phase_ != Phase::done;
    const auto raw = decode_all(read_data_registers());
    if (settings_.continuous_frequency_hz) {
      // In continuous mode nothing else clears Meas_M_Done: clear it so the next sample is a new one.
      write_register(bus_, settings_.address, m::reg_status, m::status_meas_m_done);
      s.t_s = clock_.now_s() - 0.5 * conversion_time_s();
    } else {
      s.t_s = conversion_start_s_ + 0.5 * conversion_time_s();
    }
    for (std::size_t a = 0; a < 3; ++a) {
      s.raw_counts[a] = raw[a];
      s.field_uT[static_cast<Eigen::Index>(a)] = (raw[a] - m::null_code) / m::counts_per_uT;
    }
    s.flags.saturated = at_rail(raw);
    s.identical_run = repeats_.update(raw);
  }
  s.flags.frozen = s.identical_run >= options_.frozen_after_identical;
  phase_ = Phase::idle;
  return s;
}

double Mmc5983Driver::read_temperature_C() {
  if (settings_.continuous_frequency_hz) throw std::logic_error("MMC5983MA temperature read in continuous mode");
  const double start = clock_.now_s();
  write_control0(m::ctrl0_tm_t);
  const double deadline = clock_.now_s() + 4 * m::temperature_measurement_time_s + options_.data_ready_margin_s;
  clock_.sleep_s(m::temperature_measurement_time_s);
  for (;;) {
    const double asked = clock_.now_s();
    if (read_register(bus_, settings_.address, m::reg_status) & m::status_meas_t_done) break;
    if (asked > deadline)
      throw TemperatureUnavailable(fmt::format("{}: temperature not ready after {:.1f} ms: Meas_T_Done never set",
                                               description(), (clock_.now_s() - start) * 1e3));
    clock_.sleep_s(5e-4);
  }
  const std::uint8_t raw = read_register(bus_, settings_.address, m::reg_tout);
  write_register(bus_, settings_.address, m::reg_status, m::status_meas_t_done);
  return m::temperature_C(raw);
}

SelfTestResult Mmc5983Driver::self_test() {
  SelfTestResult result;
  const std::uint8_t id = read_register(bus_, settings_.address, m::reg_product_id);
  const bool id_ok = id == m::product_id_expected;
  result.lines.push_back(fmt::format("product ID 0x{:02X} (expected 0x{:02X}): {}", id, m::product_id_expected,
                                     id_ok ? "ok" : "FAILED"));
  if (!id_ok) return result;
  result.passed = true;
  // The MMC5983MA has no pass/fail self-test register; these checks use what the part exposes. The limits
  // are the harness's (no datasheet limits in our sources): offset within ±50 µT of the null code — a board
  // overheated in soldering shows far more (DRNadler) — and a temperature within the operating range.
  const Mmc5983Settings saved = settings_;
  settings_.set_reset = true;
  settings_.continuous_frequency_hz = 0;
  initialise();  // includes the OTP_Rd_Done check
  result.lines.push_back("software reset, OTP_Rd_Done set: ok");
  const Sample pair = read();
  const Eigen::Vector3d offset = *pair.bridge_offset_uT;
  const bool offset_ok = offset.cwiseAbs().maxCoeff() <= 50.0 && !pair.flags.saturated;
  result.passed = result.passed && offset_ok;
  result.lines.push_back(fmt::format("SET/RESET bridge offset {:.3f} {:.3f} {:.3f} µT (limit ±50){}: {}", offset.x(),
                                     offset.y(), offset.z(), pair.flags.saturated ? ", a reading at the rail" : "",
                                     offset_ok ? "ok" : "FAILED"));
  result.lines.push_back(fmt::format("field with offset removed: {:.3f} {:.3f} {:.3f} µT, |B| {:.3f} µT",
                                     pair.field_uT.x(), pair.field_uT.y(), pair.field_uT.z(), pair.field_uT.norm()));
  // The temperature-done flag is known to stick on some parts: then the temperature is unavailable, which
  // costs the temperature stamps and nothing of the field measurement, so the self-test says so and goes on.
  try {
    const double t = read_temperature_C();
    const bool t_ok = t >= -40.0 && t <= 105.0;
    result.passed = result.passed && t_ok;
    result.lines.push_back(fmt::format("temperature {:.1f} °C (limit −40…105): {}", t, t_ok ? "ok" : "FAILED"));
  } catch (const TemperatureUnavailable&) {
    result.lines.push_back(
        "temperature unavailable: Meas_T_Done never set (a stuck flag some parts show; field readings are not "
        "affected, samples carry no temperature): warning");
  }
  settings_ = saved;
  initialise();
  return result;
}

}  // namespace hh::sensors
