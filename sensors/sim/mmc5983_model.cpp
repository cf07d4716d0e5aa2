// SPDX-License-Identifier: MIT
#include "sensors/sim/mmc5983_model.hpp"

#include <algorithm>
#include <cmath>

namespace hh::sensors::sim {
namespace m = mmc5983;
namespace {
ChipImperfections with_temperature(const Mmc5983ModelParams& p) {
  ChipImperfections i = p.imperfections;
  i.temperature.start_C = p.temperature_C;
  i.temperature.drift_C_per_h = p.temperature_drift_C_per_h;
  return i;
}
}  // namespace

Mmc5983ModelParams default_mmc5983_params() {
  Mmc5983ModelParams p;
  p.mounting.sensor_from_cage = sensor_from_cage_rpy_deg({-1.1, 0.4, -0.7});
  p.mounting.soft_iron << 0.987, -0.003, 0.005,  //
      -0.003, 1.013, 0.002,                      //
      0.005, 0.002, 1.004;
  p.mounting.hard_iron_uT = Eigen::Vector3d(-2.6, 1.9, -0.8);
  // A few µT of bridge offset and about 1 count/°C of drift: assumed, not datasheet figures.
  p.bridge_offset_counts = Eigen::Vector3d(420, -310, 180);
  p.offset_tempco_counts_per_C = Eigen::Vector3d(1.2, -0.8, 0.6);
  return p;
}

Mmc5983Model::Mmc5983Model(const Clock& clock, FieldSource field, Mmc5983ModelParams params)
    : RegisterChip(0x30, clock),
      params_(std::move(params)),
      physics_(params_.mounting, std::move(field), params_.seed, with_temperature(params_)) {
  set_fault(params_.fault.fault, params_.fault.from_s);
  status_ = m::status_otp_read_done;
  for (int a = 0; a < 3; ++a) {  // power-on output: the null code
    data_[2 * static_cast<std::size_t>(a)] = static_cast<std::uint8_t>(m::null_code >> 10);
  }
}

double Mmc5983Model::temperature_at_C(double t_s) const { return physics_.temperature_C(t_s); }

Eigen::Vector3d Mmc5983Model::bridge_offset_counts_at(double t_s) const {
  return params_.bridge_offset_counts + params_.offset_tempco_counts_per_C * (temperature_at_C(t_s) - 25.0);
}

double Mmc5983Model::noise_uT_rms() const {
  return params_.noise_nT_at_100Hz * 1e-3 * std::sqrt(m::bandwidth_hz(control1_ & m::ctrl1_bw_mask) / 100.0);
}

void Mmc5983Model::software_reset(double now_s) {
  control0_ = control1_ = control2_ = control3_ = 0;
  status_ = m::status_otp_read_done;
  field_start_s_.reset();
  temperature_start_s_.reset();
  cmm_active_ = false;
  polarity_ = +1;
  reset_until_s_ = now_s + m::software_reset_time_s;
}

void Mmc5983Model::latch_field(double start_s) {
  ++conversions_;
  if (fault_active(ChipFault::drdy_never)) return;
  if (!fault_active(ChipFault::frozen)) {
    const double mid = start_s + 0.5 * field_time_s();
    Eigen::Vector3d b = physics_.sample_field_uT(mid);
    if (fault_active(ChipFault::saturation)) b.x() += 2.0 * m::full_scale_uT;
    const Eigen::Vector3d offset = bridge_offset_counts_at(mid);
    const double sigma = noise_uT_rms();
    const bool inhibit[3] = {(control1_ & m::ctrl1_x_inhibit) != 0, (control1_ & m::ctrl1_yz_inhibit) != 0,
                             (control1_ & m::ctrl1_yz_inhibit) != 0};
    std::uint8_t low_bits = data_[6];
    const double bandwidth = m::bandwidth_hz(control1_ & m::ctrl1_bw_mask);
    for (int a = 0; a < 3; ++a) {
      if (inhibit[a]) continue;
      if (params_.hysteresis_threshold_uT > 0 && std::abs(b[a]) > params_.hysteresis_threshold_uT)
        residual_uT_[a] = std::copysign(params_.hysteresis_offset_uT, b[a]);
      const double noise = physics_.noise(sigma) + physics_.flicker(a, mid, sigma, bandwidth);
      const double code =
          std::round(m::null_code + offset[a] + polarity_ * m::counts_per_uT * (b[a] + residual_uT_[a] + noise));
      const auto v = static_cast<std::uint32_t>(std::clamp(code, 0.0, static_cast<double>(m::max_code)));
      data_[2 * static_cast<std::size_t>(a)] = static_cast<std::uint8_t>(v >> 10);
      data_[2 * static_cast<std::size_t>(a) + 1] = static_cast<std::uint8_t>((v >> 2) & 0xFF);
      const int shift = 6 - 2 * a;
      low_bits = static_cast<std::uint8_t>((low_bits & ~(0x3 << shift)) | ((v & 0x3) << shift));
    }
    data_[6] = static_cast<std::uint8_t>(low_bits & 0xFC);
  }
  status_ |= m::status_meas_m_done;
}

void Mmc5983Model::latch_temperature(double t_s) {
  if (fault_active(ChipFault::drdy_never) || fault_active(ChipFault::temperature_stuck)) return;
  const double code = std::round((temperature_at_C(t_s) + 75.0) * 255.0 / 200.0);
  tout_ = static_cast<std::uint8_t>(std::clamp(code, 0.0, 255.0));
  status_ |= m::status_meas_t_done;
}

void Mmc5983Model::update(double now_s) {
  if (field_start_s_ && now_s >= *field_start_s_ + field_time_s()) {
    const double start = *field_start_s_;
    field_start_s_.reset();
    latch_field(start);
  }
  if (temperature_start_s_ && now_s >= *temperature_start_s_ + m::temperature_measurement_time_s) {
    const double start = *temperature_start_s_;
    temperature_start_s_.reset();
    latch_temperature(start);
  }
  if (cmm_active_) {
    const auto done = static_cast<std::int64_t>(std::floor((now_s - cmm_start_s_) / cmm_period_s_));
    if (done > cmm_done_) {
      const double end = cmm_start_s_ + static_cast<double>(done) * cmm_period_s_;
      latch_field(end - field_time_s());
      cmm_done_ = done;
    }
  }
}

std::uint8_t Mmc5983Model::read_register(std::uint8_t reg) {
  if (reg <= m::reg_xyzout2) return data_[reg];
  if (reg == m::reg_tout) return tout_;
  if (reg == m::reg_status) return status_;
  if (reg == m::reg_product_id) return m::product_id_expected;
  return 0x00;  // the control registers are write-only; the rest is reserved
}

void Mmc5983Model::write_register(std::uint8_t reg, std::uint8_t value) {
  const double now = now_s();
  update(now);
  switch (reg) {
    case m::reg_status:
      status_ &= static_cast<std::uint8_t>(~(value & (m::status_meas_m_done | m::status_meas_t_done)));
      return;
    case m::reg_control0:
      control0_ = value & (m::ctrl0_int_meas_done_en | m::ctrl0_auto_sr_en);
      if (value & m::ctrl0_set) polarity_ = +1;
      if (value & m::ctrl0_reset) polarity_ = -1;
      if (value & (m::ctrl0_set | m::ctrl0_reset)) residual_uT_.setZero();  // the pulse re-magnetises the film
      if ((value & m::ctrl0_tm_m) && !field_start_s_) {
        field_start_s_ = now;
        status_ &= static_cast<std::uint8_t>(~m::status_meas_m_done);
      } else if ((value & m::ctrl0_tm_t) && !temperature_start_s_) {
        temperature_start_s_ = now;
        status_ &= static_cast<std::uint8_t>(~m::status_meas_t_done);
      }
      if (value & m::ctrl0_otp_read) status_ |= m::status_otp_read_done;
      return;
    case m::reg_control1:
      if (value & m::ctrl1_sw_rst) {
        software_reset(now);
        return;
      }
      control1_ = value;
      return;
    case m::reg_control2: {
      control2_ = value;
      const int hz = m::cm_frequency_hz(value & m::ctrl2_cm_freq_mask);
      cmm_active_ = (value & m::ctrl2_cmm_en) && hz > 0;
      if (cmm_active_) {
        cmm_start_s_ = now;
        cmm_done_ = 0;
        cmm_period_s_ = std::max(1.0 / hz, field_time_s());
      }
      return;
    }
    case m::reg_control3:
      control3_ = value;
      return;
    default:
      return;  // read-only or reserved: ignored
  }
}

ChipTruth Mmc5983Model::truth() const {
  ChipTruth t = physics_.truth(SensorKind::mmc5983, 0x30, params_.seed, fault(), now_s());
  if (params_.hysteresis_threshold_uT > 0) {
    t.hysteresis_threshold_uT = params_.hysteresis_threshold_uT;
    t.hysteresis_offset_uT = params_.hysteresis_offset_uT;
  }
  t.noise_uT_rms = Eigen::Vector3d::Constant(noise_uT_rms());
  t.lsb_uT = Eigen::Vector3d::Constant(1.0 / m::counts_per_uT);
  t.saturation_uT = m::full_scale_uT;
  const double now = now_s();
  t.temperature_C = temperature_at_C(now);
  t.bridge_offset_uT = bridge_offset_counts_at(now) / m::counts_per_uT;
  t.offset_tempco_uT_per_C = params_.offset_tempco_counts_per_C / m::counts_per_uT;
  return t;
}

}  // namespace hh::sensors::sim
