// SPDX-License-Identifier: MIT
#include "sensors/sim/rm3100_model.hpp"

#include <algorithm>
#include <cmath>

namespace hh::sensors::sim {
namespace r = rm3100;
namespace {

constexpr std::array<std::uint8_t, 3> axis_bits{0x10, 0x20, 0x40};  // PMX/PMY/PMZ and CMX/CMY/CMZ

// LR periods × oscillator timeout, twice per axis (assumed: the manual gives no BIST duration).
double bist_time_s(std::uint8_t bist) {
  const int periods_code = std::max(1, bist & r::bist_periods_mask);
  const int timeout_code = std::max(1, (bist & r::bist_timeout_mask) >> 2);
  return 3 * 2 * (1 << (periods_code - 1)) * 30e-6 * (1 << (timeout_code - 1));
}

bool writable(std::uint8_t reg) {
  return reg == r::reg_poll || reg == r::reg_cmm || (reg >= r::reg_ccx && reg <= r::reg_tmrc) ||
         (reg >= 0x0C && reg <= 0x23) || reg == r::reg_bist || reg == r::reg_hshake;
}

}  // namespace

Rm3100ModelParams default_rm3100_params() {
  Rm3100ModelParams p;
  p.mounting.sensor_from_cage = sensor_from_cage_rpy_deg({0.6, -0.9, 1.3});
  p.mounting.soft_iron << 1.012, 0.004, -0.002,  //
      0.004, 0.991, 0.003,                       //
      -0.002, 0.003, 1.006;
  p.mounting.hard_iron_uT = Eigen::Vector3d(3.2, -1.7, 2.4);
  return p;
}

Rm3100Model::Rm3100Model(const Clock& clock, FieldSource field, Rm3100ModelParams params)
    : RegisterChip(params.address, clock),
      params_(std::move(params)),
      physics_(params_.mounting, std::move(field), params_.seed, params_.imperfections) {
  set_fault(params_.fault.fault, params_.fault.from_s);
  for (int axis = 0; axis < 3; ++axis) {
    regs_[r::reg_ccx + 2 * axis] = r::default_cycle_count >> 8;
    regs_[r::reg_ccx + 2 * axis + 1] = r::default_cycle_count & 0xFF;
  }
  regs_[r::reg_tmrc] = r::tmrc_default;
  regs_[r::reg_hshake] = r::hshake_default;
  regs_[r::reg_revid] = r::revid_expected;
}

std::uint16_t Rm3100Model::cycle_count(int axis) const {
  return static_cast<std::uint16_t>((regs_[r::reg_ccx + 2 * axis] << 8) | regs_[r::reg_ccx + 2 * axis + 1]);
}

double Rm3100Model::axis_time_s(int axis) const {
  // A cycle count of 0 would never finish on the real chip either; treat it as 1.
  return r::axis_conversion_time_s(std::max<std::uint16_t>(1, cycle_count(axis)));
}

double Rm3100Model::conversion_time_s(std::uint8_t axes) const {
  double t = 0;
  for (int axis = 0; axis < 3; ++axis)
    if (axes & axis_bits[static_cast<std::size_t>(axis)]) t += axis_time_s(axis);
  return t;
}

Eigen::Vector3d Rm3100Model::noise_uT_rms() const {
  Eigen::Vector3d sigma;
  for (int axis = 0; axis < 3; ++axis)
    sigma[axis] = params_.noise_nT_at_cc200 * 1e-3 * std::sqrt(200.0 / std::max<std::uint16_t>(1, cycle_count(axis)));
  return sigma;
}

void Rm3100Model::set_drdy() {
  if (!fault_active(ChipFault::drdy_never)) drdy_ = true;
}

void Rm3100Model::latch(double start_s, std::uint8_t axes) {
  ++conversions_;
  if (fault_active(ChipFault::drdy_never)) return;  // the conversion hangs: no data, no DRDY
  if (!fault_active(ChipFault::frozen)) {
    const Eigen::Vector3d sigma = noise_uT_rms();
    double t = start_s;
    for (int axis = 0; axis < 3; ++axis) {
      if (!(axes & axis_bits[static_cast<std::size_t>(axis)])) continue;
      const double dt = axis_time_s(axis);
      // Axes convert one after the other: each sees the field at the middle of its own window.
      Eigen::Vector3d b = physics_.sample_field_uT(t + 0.5 * dt);
      if (fault_active(ChipFault::saturation)) b.x() += 2.0 * params_.saturation_uT;
      const double gain = r::gain_counts_per_uT(cycle_count(axis));
      const double rail = std::round(params_.saturation_uT * gain);
      double noise = physics_.noise(sigma[axis]);
      // The conversion integrates over its window: a noise bandwidth of about 1/(2·window).
      noise += physics_.flicker(axis, t + 0.5 * dt, sigma[axis], 0.5 / dt);
      const double counts = std::round(gain * (b[axis] + noise));
      results_[static_cast<std::size_t>(axis)] = static_cast<std::int32_t>(std::clamp(counts, -rail, rail));
      t += dt;
    }
  }
  set_drdy();
}

void Rm3100Model::finish_bist() {
  std::uint8_t ok = 0;
  if (!fault_active(ChipFault::bist_fail)) ok = r::bist_xok | r::bist_yok | r::bist_zok;
  regs_[r::reg_bist] = static_cast<std::uint8_t>((regs_[r::reg_bist] & 0x8F) | ok);
  set_drdy();
}

void Rm3100Model::stop_cmm() {
  cmm_active_ = false;
  regs_[r::reg_cmm] &= static_cast<std::uint8_t>(~r::cmm_start);
}

void Rm3100Model::update(double now_s) {
  if (single_start_s_) {
    const double duration = single_is_bist_ ? bist_time_s(regs_[r::reg_bist]) : conversion_time_s(single_axes_);
    if (now_s >= *single_start_s_ + duration) {
      const double start = *single_start_s_;
      single_start_s_.reset();
      if (single_is_bist_)
        finish_bist();
      else
        latch(start, single_axes_);
    }
  }
  if (cmm_active_) {
    const auto done = static_cast<std::int64_t>(std::floor((now_s - cmm_start_s_) / cmm_period_s_));
    if (done > cmm_done_) {
      // Only the latest completed conversion is visible; earlier ones were overwritten.
      const double end = cmm_start_s_ + static_cast<double>(done) * cmm_period_s_;
      latch(end - conversion_time_s(cmm_axes_), cmm_axes_);
      cmm_done_ = done;
    }
  }
}

std::uint8_t Rm3100Model::read_register(std::uint8_t reg) {
  if (reg >= r::reg_mx && reg < r::reg_mx + 9) {
    const auto axis = static_cast<std::size_t>((reg - r::reg_mx) / 3);
    const int byte = (reg - r::reg_mx) % 3;
    const auto u = static_cast<std::uint32_t>(results_[axis]) & 0xFFFFFFu;
    return static_cast<std::uint8_t>(u >> (8 * (2 - byte)));
  }
  if (reg == r::reg_status) return drdy_ ? r::status_drdy : 0x00;
  if (reg == r::reg_cmm) {
    // Reading CMM ends continuous mode (kuevpr's driver notes it).
    const std::uint8_t value = regs_[r::reg_cmm];
    stop_cmm();
    return value;
  }
  if (reg > r::last_register) return 0x00;
  return regs_[reg];
}

void Rm3100Model::after_read(std::uint8_t first, std::size_t count) {
  const std::size_t last = first + count;  // exclusive
  const bool results_read = first < r::reg_mx + 9 && last > r::reg_mx;
  if (!results_read) return;
  if (!drdy_) regs_[r::reg_hshake] |= r::hshake_nack2;
  if (regs_[r::reg_hshake] & r::hshake_drc1) drdy_ = false;
}

void Rm3100Model::write_register(std::uint8_t reg, std::uint8_t value) {
  const double now = now_s();
  update(now);
  if (regs_[r::reg_hshake] & r::hshake_drc0) drdy_ = false;
  if (!writable(reg)) {
    regs_[r::reg_hshake] |= r::hshake_nack0;
    return;
  }
  switch (reg) {
    case r::reg_poll:
      if (cmm_active_) {
        regs_[r::reg_hshake] |= r::hshake_nack1;  // POLL is ignored while CMM runs
        return;
      }
      regs_[r::reg_poll] = value;
      if (value & r::poll_xyz) {
        single_start_s_ = now;
        single_axes_ = value & r::poll_xyz;
        single_is_bist_ = (regs_[r::reg_bist] & r::bist_ste) != 0;
        if (single_is_bist_) regs_[r::reg_bist] &= 0x8F;  // clear the previous XOK/YOK/ZOK
      }
      return;
    case r::reg_cmm:
      regs_[r::reg_cmm] = value;
      if ((value & r::cmm_start) && (value & r::cmm_xyz)) {
        if (single_start_s_) regs_[r::reg_hshake] |= r::hshake_nack1;
        cmm_active_ = true;
        cmm_axes_ = value & r::cmm_xyz;
        cmm_start_s_ = now;
        cmm_done_ = 0;
        cmm_period_s_ = std::max(conversion_time_s(cmm_axes_),
                                 r::tmrc_period_s(std::clamp(regs_[r::reg_tmrc], r::tmrc_fastest, r::tmrc_slowest)));
      } else {
        cmm_active_ = false;
      }
      return;
    case r::reg_tmrc:
      regs_[r::reg_tmrc] = value;
      stop_cmm();  // writing TMRC ends continuous mode
      return;
    case r::reg_bist:
      regs_[r::reg_bist] = value & 0x8F;  // XOK/YOK/ZOK are read-only
      return;
    case r::reg_hshake:
      regs_[r::reg_hshake] = static_cast<std::uint8_t>((regs_[r::reg_hshake] & 0x70) | (value & 0x0F));
      return;
    default:
      regs_[reg] = value;
      return;
  }
}

ChipTruth Rm3100Model::truth() const {
  ChipTruth t = physics_.truth(SensorKind::rm3100, params_.address, params_.seed, fault(), now_s());
  t.noise_uT_rms = noise_uT_rms();
  for (int axis = 0; axis < 3; ++axis) t.lsb_uT[axis] = 1.0 / r::gain_counts_per_uT(cycle_count(axis));
  t.saturation_uT = params_.saturation_uT;
  return t;
}

}  // namespace hh::sensors::sim
