// SPDX-License-Identifier: MIT
#include "sensors/sim/sensor_physics.hpp"

#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

namespace hh::sensors::sim {
namespace {
constexpr double deg = std::numbers::pi / 180.0;
}  // namespace

double TemperatureProfile::at_C(double t_s) const {
  double t = start_C + drift_C_per_h * t_s / 3600.0;
  if (warmup_C != 0) t += warmup_C * (1 - std::exp(-std::max(0.0, t_s) / warmup_tau_s));
  if (swing_C != 0) t += swing_C * std::sin(2 * std::numbers::pi * t_s / swing_period_s);
  return t;
}

bool PopulationSpread::any() const {
  return sensitivity_sigma_relative > 0 || cross_axis_sigma > 0 || nonorthogonality_sigma_deg > 0 ||
         mounting_sigma_deg > 0 || hard_iron_sigma_uT.maxCoeff() > 0 || linearity_fraction > 0 ||
         sensitivity_tempco_sigma_per_C > 0 || offset_tempco_sigma_uT_per_C > 0;
}

void draw_chip(const PopulationSpread& p, std::mt19937_64& rng, MountingParams& mounting, ChipImperfections& imp) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::bernoulli_distribution coin(0.5);
  if (p.mounting_sigma_deg > 0) {
    std::array<double, 3> rpy{};
    for (double& a : rpy) a = p.mounting_sigma_deg * gauss(rng);
    mounting.sensor_from_cage = sensor_from_cage_rpy_deg(rpy);
  }
  if (p.sensitivity_sigma_relative > 0 || p.cross_axis_sigma > 0 || p.nonorthogonality_sigma_deg > 0) {
    Eigen::Matrix3d shape = Eigen::Matrix3d::Identity();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        if (r != c) shape(r, c) += p.cross_axis_sigma * gauss(rng);
    // Non-orthogonal sensing axes: Y tilted towards X, Z towards X and Y (the lower triangle).
    shape(1, 0) += p.nonorthogonality_sigma_deg * deg * gauss(rng);
    shape(2, 0) += p.nonorthogonality_sigma_deg * deg * gauss(rng);
    shape(2, 1) += p.nonorthogonality_sigma_deg * deg * gauss(rng);
    Eigen::Vector3d gain;
    for (int k = 0; k < 3; ++k) gain(k) = 1 + p.sensitivity_sigma_relative * gauss(rng);
    mounting.soft_iron = gain.asDiagonal() * shape;
  }
  if (p.hard_iron_sigma_uT.maxCoeff() > 0 || p.hard_iron_mean_uT.cwiseAbs().maxCoeff() > 0)
    for (int k = 0; k < 3; ++k)
      mounting.hard_iron_uT(k) = p.hard_iron_mean_uT(k) + p.hard_iron_sigma_uT(k) * gauss(rng);
  if (p.linearity_fraction > 0) {
    // Deviation k2·R² + k3·R³ at the range's end R reaches the datasheet figure L·R when both signs agree.
    const double r = p.linearity_range_uT, l = p.linearity_fraction;
    for (int k = 0; k < 3; ++k) {
      imp.quadratic_per_uT(k) = (coin(rng) ? 0.5 : -0.5) * l / r;
      imp.cubic_per_uT2(k) = (coin(rng) ? 0.5 : -0.5) * l / (r * r);
    }
  }
  if (p.sensitivity_tempco_sigma_per_C > 0)
    for (int k = 0; k < 3; ++k) imp.sensitivity_tempco_per_C(k) = p.sensitivity_tempco_sigma_per_C * gauss(rng);
  if (p.offset_tempco_sigma_uT_per_C > 0)
    for (int k = 0; k < 3; ++k) imp.offset_tempco_uT_per_C(k) = p.offset_tempco_sigma_uT_per_C * gauss(rng);
}

Eigen::Matrix3d sensor_from_cage_rpy_deg(const std::array<double, 3>& rpy) {
  const Eigen::Matrix3d cage_from_sensor = (Eigen::AngleAxisd(rpy[2] * deg, Eigen::Vector3d::UnitZ()) *
                                            Eigen::AngleAxisd(rpy[1] * deg, Eigen::Vector3d::UnitY()) *
                                            Eigen::AngleAxisd(rpy[0] * deg, Eigen::Vector3d::UnitX()))
                                               .toRotationMatrix();
  return cage_from_sensor.transpose();
}

FlickerNoise::FlickerNoise(double corner_hz, double white_density, std::uint64_t seed, int decades) : rng_(seed) {
  const double variance = white_density * corner_hz * std::log(10.0);
  for (int k = 0; k < decades; ++k) {
    tau_s_.push_back(1.0 / (2 * std::numbers::pi * corner_hz * std::pow(10.0, -k)));
    sigma_.push_back(std::sqrt(variance));
  }
  state_.assign(tau_s_.size(), 0.0);
}

double FlickerNoise::stationary_variance() const {
  double v = 0;
  for (double s : sigma_) v += s * s;
  return v;
}

double FlickerNoise::at(double t_s) {
  if (!started_) {
    for (std::size_t k = 0; k < state_.size(); ++k) state_[k] = sigma_[k] * normal_(rng_);
    started_ = true;
  } else {
    const double dt = std::max(0.0, t_s - last_t_);
    for (std::size_t k = 0; k < state_.size(); ++k) {
      const double a = std::exp(-dt / tau_s_[k]);
      state_[k] = a * state_[k] + sigma_[k] * std::sqrt(1 - a * a) * normal_(rng_);
    }
  }
  last_t_ = std::max(last_t_, t_s);
  double sum = 0;
  for (double s : state_) sum += s;
  return sum;
}

SensorPhysics::SensorPhysics(MountingParams mounting, FieldSource field, std::uint64_t seed,
                             ChipImperfections imperfections)
    : mounting_(std::move(mounting)),
      field_(std::move(field)),
      imperfections_(std::move(imperfections)),
      rng_(seed),
      jitter_rng_(seed * 0x9E3779B97F4A7C15ull + 5),
      seed_(seed) {
  mounting_.soft_iron =
      (Eigen::Vector3d::Ones() + 1e-6 * imperfections_.shift_scale_ppm).asDiagonal() * mounting_.soft_iron;
  mounting_.hard_iron_uT += imperfections_.shift_offset_uT;
}

Eigen::Vector3d SensorPhysics::sensed_field_uT(double t_s) const {
  Eigen::Vector3d x = mounting_.soft_iron * (mounting_.sensor_from_cage * field_(t_s)) + mounting_.hard_iron_uT;
  const ChipImperfections& i = imperfections_;
  if (i.quadratic_per_uT.cwiseAbs().maxCoeff() > 0 || i.cubic_per_uT2.cwiseAbs().maxCoeff() > 0)
    x = x + i.quadratic_per_uT.cwiseProduct(x.cwiseProduct(x)) +
        i.cubic_per_uT2.cwiseProduct(x.cwiseProduct(x).cwiseProduct(x));
  if (i.sensitivity_tempco_per_C.cwiseAbs().maxCoeff() > 0 || i.offset_tempco_uT_per_C.cwiseAbs().maxCoeff() > 0) {
    const double dt = temperature_C(t_s) - 25.0;
    x = x.cwiseProduct(Eigen::Vector3d::Ones() + dt * i.sensitivity_tempco_per_C) + dt * i.offset_tempco_uT_per_C;
  }
  return x;
}

Eigen::Vector3d SensorPhysics::sample_field_uT(double t_s) {
  if (imperfections_.sample_jitter_s <= 0) return sensed_field_uT(t_s);
  return sensed_field_uT(t_s + imperfections_.sample_jitter_s * normal_(jitter_rng_));
}

double SensorPhysics::noise(double sigma) { return sigma > 0 ? sigma * normal_(rng_) : 0.0; }

double SensorPhysics::flicker(int axis, double t_s, double sigma_uT, double bandwidth_hz) {
  if (imperfections_.flicker_corner_hz <= 0 || sigma_uT <= 0) return 0.0;
  if (flicker_.empty())
    for (int k = 0; k < 3; ++k)
      flicker_.emplace_back(imperfections_.flicker_corner_hz, sigma_uT * sigma_uT / bandwidth_hz,
                            seed_ * 31 + 1000 + static_cast<std::uint64_t>(k));
  return flicker_[static_cast<std::size_t>(axis)].at(t_s);
}

ChipTruth SensorPhysics::truth(SensorKind sensor, std::uint8_t address, std::uint64_t seed, const FaultPlan& fault,
                               double now_s) const {
  ChipTruth t;
  t.sensor = sensor;
  t.address = address;
  t.seed = seed;
  t.sensor_from_cage = mounting_.sensor_from_cage;
  t.soft_iron = mounting_.soft_iron;
  t.hard_iron_uT = mounting_.hard_iron_uT;
  t.K = K();
  t.b_uT = mounting_.hard_iron_uT;
  t.fault = std::string(fault_name(fault.fault));
  t.fault_from_s = fault.from_s;
  const ChipImperfections& i = imperfections_;
  t.position_m = i.position_m;
  t.quadratic_per_uT = i.quadratic_per_uT;
  t.cubic_per_uT2 = i.cubic_per_uT2;
  t.sensitivity_tempco_per_C = i.sensitivity_tempco_per_C;
  t.board_offset_tempco_uT_per_C = i.offset_tempco_uT_per_C;
  t.flicker_corner_hz = i.flicker_corner_hz;
  t.sample_jitter_s = i.sample_jitter_s;
  t.board_temperature_C = temperature_C(now_s);
  t.temperature_profile = {i.temperature.start_C,      i.temperature.drift_C_per_h, i.temperature.warmup_C,
                           i.temperature.warmup_tau_s, i.temperature.swing_C,       i.temperature.swing_period_s};
  return t;
}

}  // namespace hh::sensors::sim
