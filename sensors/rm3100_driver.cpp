// SPDX-License-Identifier: MIT
#include "sensors/rm3100_driver.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace hh::sensors {
namespace r = rm3100;

Rm3100Driver::Rm3100Driver(I2cBus& bus, Clock& clock, Rm3100Settings settings, DriverOptions options)
    : Magnetometer(bus, clock, options), settings_(settings) {
  validate(settings_);
}

void Rm3100Driver::validate(const Rm3100Settings& s) {
  if (s.address < 0x20 || s.address > 0x23)
    throw InputError(
        fmt::format("RM3100 address {} is not one of 0x20–0x23 (set by pins SA0/SA1)", format_address(s.address)));
  for (int axis = 0; axis < 3; ++axis) {
    const auto cc = s.cycle_count[static_cast<std::size_t>(axis)];
    if (cc < r::min_cycle_count || cc > r::max_cycle_count)
      throw InputError(
          fmt::format("RM3100 cycle count {} ({} axis) outside {}–{}: the gain is only "
                      "characterised there (PNI), and below 30 quantisation dominates",
                      cc, "XYZ"[axis], r::min_cycle_count, r::max_cycle_count));
  }
  if (s.tmrc < r::tmrc_fastest || s.tmrc > r::tmrc_slowest)
    throw InputError(fmt::format("RM3100 TMRC 0x{:02X} outside 0x92–0x9F", s.tmrc));
}

std::string Rm3100Driver::description() const {
  return fmt::format("RM3100 at {} on {}", format_address(settings_.address), bus_.description());
}

double Rm3100Driver::conversion_time_s() const {
  double t = 0;
  for (const auto cc : settings_.cycle_count) t += r::axis_conversion_time_s(cc);
  return t;
}

double Rm3100Driver::measurement_time_s() const {
  // In CMM the chip converts at the TMRC rate, but never faster than its cycle counts allow.
  return settings_.continuous ? std::max(conversion_time_s(), r::tmrc_period_s(settings_.tmrc)) : conversion_time_s();
}

double Rm3100Driver::max_rate_hz() const { return 1.0 / measurement_time_s(); }

void Rm3100Driver::initialise() {
  const std::uint8_t revid = read_register(bus_, settings_.address, r::reg_revid);
  if (revid != r::revid_expected)
    throw HardwareError(
        fmt::format("{}: REVID reads 0x{:02X}, expected 0x{:02X}: not an RM3100, or the wrong "
                    "address",
                    description(), revid, r::revid_expected));
  // Leave any continuous mode or self-test a previous program left running.
  write_register(bus_, settings_.address, r::reg_cmm, 0x00);
  write_register(bus_, settings_.address, r::reg_bist, 0x00);
  std::array<std::uint8_t, 6> cc{};
  for (std::size_t axis = 0; axis < 3; ++axis) {
    cc[2 * axis] = static_cast<std::uint8_t>(settings_.cycle_count[axis] >> 8);
    cc[2 * axis + 1] = static_cast<std::uint8_t>(settings_.cycle_count[axis] & 0xFF);
  }
  write_registers(bus_, settings_.address, r::reg_ccx, cc);
  std::array<std::uint8_t, 6> check{};
  read_registers(bus_, settings_.address, r::reg_ccx, check);
  if (check != cc)
    throw HardwareError(fmt::format("{}: cycle counts read back {}/{}/{} after writing {}/{}/{}", description(),
                                    (check[0] << 8) | check[1], (check[2] << 8) | check[3],
                                    (check[4] << 8) | check[5], settings_.cycle_count[0], settings_.cycle_count[1],
                                    settings_.cycle_count[2]));
  if (settings_.continuous) {
    // TMRC before CMM: writing TMRC ends a running CMM.
    write_register(bus_, settings_.address, r::reg_tmrc, settings_.tmrc);
    const std::uint8_t tmrc = read_register(bus_, settings_.address, r::reg_tmrc);
    if (tmrc != settings_.tmrc)
      throw HardwareError(
          fmt::format("{}: TMRC reads 0x{:02X} after writing 0x{:02X}", description(), tmrc, settings_.tmrc));
    write_register(bus_, settings_.address, r::reg_cmm, r::cmm_xyz | r::cmm_drdm_all_axes | r::cmm_start);
    start_s_ = clock_.now_s();
  }
  repeats_.reset();
  measuring_ = false;
  ready_ = false;
}

void Rm3100Driver::start_measurement() {
  const double now = clock_.now_s();
  if (!settings_.continuous) write_register(bus_, settings_.address, r::reg_poll, r::poll_xyz);
  start_s_ = now;
  measuring_ = true;
  ready_ = false;
  // In CMM the next result may already be there; otherwise it is due one conversion after the start.
  next_poll_s_ = settings_.continuous ? now : now + conversion_time_s();
  // From when the POLL was acknowledged: a host that was descheduled on the way does not make the chip late.
  deadline_s_ = clock_.now_s() + 4 * measurement_time_s() + options_.data_ready_margin_s;
}

bool Rm3100Driver::data_ready() {
  if (!measuring_) throw std::logic_error("Rm3100Driver::data_ready() before start_measurement()");
  if (ready_) return true;
  const double now = clock_.now_s();
  if (now < next_poll_s_) return false;
  const std::uint8_t status = read_register(bus_, settings_.address, r::reg_status);
  const double after = clock_.now_s();
  if (status & r::status_drdy) {
    ready_ = true;
    ready_s_ = after;
    return true;
  }
  // "Not ready" is only known for the moment the status was asked for: a host descheduled after the reply
  // (a loaded machine in real time) must not turn a chip that was merely not ready yet into a fault.
  if (now > deadline_s_) throw_not_ready(after - start_s_, "DRDY");
  next_poll_s_ = after + std::max(0.1 * conversion_time_s(), 2e-4);
  return false;
}

Sample Rm3100Driver::read_result() {
  std::array<std::uint8_t, 9> bytes{};
  read_registers(bus_, settings_.address, r::reg_mx, bytes);
  Sample s;
  s.sensor = SensorKind::rm3100;
  s.settings = settings_;
  s.flags.stale = !ready_;
  // Single: the middle of the conversion after the POLL. CMM: the conversion that ended before DRDY was seen.
  const double conversion = conversion_time_s();
  s.t_s =
      settings_.continuous ? (ready_ ? ready_s_ : clock_.now_s()) - 0.5 * conversion : start_s_ + 0.5 * conversion;
  for (std::size_t axis = 0; axis < 3; ++axis) {
    const std::int32_t counts = r::decode_24bit(bytes[3 * axis], bytes[3 * axis + 1], bytes[3 * axis + 2]);
    const std::uint16_t cc = settings_.cycle_count[axis];
    s.raw_counts[axis] = counts;
    s.field_uT[static_cast<Eigen::Index>(axis)] = counts / r::gain_counts_per_uT(cc);
    if (std::abs(counts) >= r::full_scale_counts(cc)) s.flags.saturated = true;
  }
  s.identical_run = repeats_.update(s.raw_counts);
  s.flags.frozen = s.identical_run >= options_.frozen_after_identical;
  measuring_ = false;
  ready_ = false;
  return s;
}

SelfTestResult Rm3100Driver::self_test() {
  SelfTestResult result;
  result.passed = true;
  const std::uint8_t revid = read_register(bus_, settings_.address, r::reg_revid);
  const bool id_ok = revid == r::revid_expected;
  result.lines.push_back(
      fmt::format("REVID 0x{:02X} (expected 0x{:02X}): {}", revid, r::revid_expected, id_ok ? "ok" : "FAILED"));
  if (!id_ok) {
    result.passed = false;
    return result;
  }
  // BIST: STE with the longest LR timeout and 4 periods, then a POLL runs it; DRDY says it is done.
  write_register(bus_, settings_.address, r::reg_cmm, 0x00);
  write_register(bus_, settings_.address, r::reg_bist, r::bist_run);
  write_register(bus_, settings_.address, r::reg_poll, r::poll_xyz);
  const double start = clock_.now_s();
  const double deadline = start + 0.1;
  for (;;) {
    clock_.sleep_s(1e-3);
    if (read_register(bus_, settings_.address, r::reg_status) & r::status_drdy) break;
    if (clock_.now_s() > deadline)
      throw HardwareError(fmt::format("{}: self-test did not finish within 100 ms: DRDY never set", description()));
  }
  const std::uint8_t bist = read_register(bus_, settings_.address, r::reg_bist);
  write_register(bus_, settings_.address, r::reg_bist, 0x00);
  const std::array<std::uint8_t, 3> ok_bits{r::bist_xok, r::bist_yok, r::bist_zok};
  for (std::size_t axis = 0; axis < 3; ++axis) {
    const bool ok = (bist & ok_bits[axis]) != 0;
    result.passed = result.passed && ok;
    result.lines.push_back(fmt::format("BIST {} LR oscillator: {}", "XYZ"[axis], ok ? "ok" : "FAILED"));
  }
  // Restore the settings and take one ordinary measurement to show the chip still measures.
  initialise();
  const Sample s = read();
  const bool sample_ok = s.flags.good();
  result.passed = result.passed && sample_ok;
  result.lines.push_back(fmt::format("measurement ({}): {:.3f} {:.3f} {:.3f} µT, |B| {:.3f} µT{}",
                                     describe(settings_), s.field_uT.x(), s.field_uT.y(), s.field_uT.z(),
                                     s.field_uT.norm(), sample_ok ? "" : " FAILED: " + s.flags.to_string()));
  return result;
}

}  // namespace hh::sensors
