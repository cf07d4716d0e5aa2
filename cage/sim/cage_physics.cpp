// SPDX-License-Identifier: MIT
#include "cage/sim/cage_physics.hpp"

#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "common/errors.hpp"

namespace hh::cage::sim {
namespace {
constexpr double hot_switch_threshold_A = 0.01;
constexpr std::size_t max_segments = 256;
constexpr std::size_t max_events = 200000;
}  // namespace

Eigen::Vector3d SimulatedCageTruth::ambient_uT(double t_s) const {
  Eigen::Vector3d b = ambient_base_uT;
  const double w = 2 * std::numbers::pi / ambient_drift_period_s;
  for (int k = 0; k < 3; ++k)
    b(k) += ambient_drift_amplitude_uT * std::sin(w * (t_s - start_s) + ambient_drift_phase_rad(k));
  for (const auto& step : ambient_steps)
    if (step.t_s <= t_s) b += step.delta_uT;
  if (mains_pickup_uT > 0)
    for (int k = 0; k < 3; ++k)
      b(k) += mains_pickup_uT * std::sin(2 * std::numbers::pi * mains_hz * t_s + mains_phase_rad(k));
  return b;
}

CagePhysics::CagePhysics(const CageConfig& cage, const SimParameters& params, double start_s)
    : walk_(params.ambient_random_walk_uT_per_sqrt_h, start_s, params.seed * 0x9E3779B97F4A7C15ull + 17) {
  const std::uint64_t truth_seed = params.truth_seed.value_or(params.seed);
  std::mt19937_64 rng(truth_seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> phase(0.0, 2 * std::numbers::pi);
  truth_.seed = params.seed;
  truth_.start_s = start_s;
  if (params.true_coil_matrix_uT_per_A) {
    truth_.coil_matrix_uT_per_A = *params.true_coil_matrix_uT_per_A;
  } else {
    truth_.coil_matrix_uT_per_A =
        draw_coil_matrix(cage.coil_matrix_uT_per_A, params.coil_matrix_error_relative, rng, gauss);
  }
  Eigen::Vector3d lab;
  if (params.lab_field_uT)
    lab = *params.lab_field_uT;
  else if (cage.given_ambient_uT)
    lab = *cage.given_ambient_uT;
  else if (cage.model_ambient_uT)
    lab = *cage.model_ambient_uT;
  else
    throw InputError(
        fmt::format("{}: the cage's ambient is \"model\" and nobody evaluated it "
                    "(hh::cage::resolve_model_ambient); or give the simulated lab field as "
                    "lab_field_uT = [x, y, z] in the [cage] section of the simulation config",
                    cage.where_ambient));
  truth_.ambient_offset_uT = params.ambient_offset_uT;
  truth_.ambient_base_uT = lab + params.ambient_offset_uT;
  truth_.ambient_drift_amplitude_uT = params.ambient_drift_amplitude_uT;
  truth_.ambient_drift_period_s = params.ambient_drift_period_s;
  for (int k = 0; k < 3; ++k) truth_.ambient_drift_phase_rad(k) = phase(rng);
  for (std::size_t i = 0; i < 3; ++i) {
    const AxisConfig& ac = cage.axes[i];
    SupplyTruth& s = truth_.supplies[i];
    s.gain = 1 + params.supply_gain_error_relative * gauss(rng);
    s.offset_A = params.supply_offset_error_A * gauss(rng);
    s.resistance_ohm = ac.coil_resistance_ohm * (1 + params.coil_resistance_error_relative * gauss(rng));
    s.inductance_H = ac.coil_inductance_H.value_or(params.coil_inductance_H);
    AxisState a;
    a.polarity = ac.polarity;
    a.relays = ac.relays;
    a.bipolar = ac.profile.signed_current;
    a.circuit = ac.polarity == PolarityMethod::relay ? Circuit::open : Circuit::positive;
    a.history.push_back({start_s, 0, 0, s.tau_s(), false});
    axes_.push_back(std::move(a));
  }
  // The effects the ideal simulation lacks draw from their own generator, so the draws above (and with them
  // the ideal simulation) stay as they are whatever is switched on.
  std::mt19937_64 more(params.seed ^ 0x51A7E5EEDull);
  // The cage's own statement, when it makes one and the profile asks for it, replaces the profile's figures
  // for the matrix, the ambient and the supplies (from a generator of its own: the draws above stay as they are).
  const bool stated = params.draw_from_stated_uncertainty && cage.uncertainty && !params.true_coil_matrix_uT_per_A;
  std::mt19937_64 statement(truth_seed ^ 0x57A7EDull);
  if (stated) {
    const CageUncertainty& u = *cage.uncertainty;
    Eigen::Matrix3d m = cage.coil_matrix_uT_per_A;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m(r, c) += u.matrix_sigma_uT_per_A(r, c) * gauss(statement);
    truth_.coil_matrix_uT_per_A = m;
    for (std::size_t i = 0; i < 3; ++i) {
      const int k = static_cast<int>(i);
      truth_.supplies[i].gain = 1 + u.current_gain_sigma_relative(k) * gauss(statement);
      truth_.supplies[i].offset_A = u.current_offset_sigma_A(k) * gauss(statement);
    }
  }
  if (!params.true_coil_matrix_uT_per_A) {
    if (params.coil_nonorthogonality_sigma_deg > 0 && !stated)
      truth_.coil_matrix_uT_per_A =
          tilt_coil_axes(truth_.coil_matrix_uT_per_A, params.coil_nonorthogonality_sigma_deg, more);
    truth_.coil_matrix_uT_per_A = truth_.coil_matrix_uT_per_A * params.truth_scale.asDiagonal();
    truth_.truth_scale = params.truth_scale;
  }
  if (stated) {
    for (int k = 0; k < 3; ++k) truth_.ambient_error_uT(k) = cage.uncertainty->ambient_sigma_uT(k) * gauss(statement);
    truth_.ambient_offset_uT = truth_.ambient_error_uT;
    truth_.ambient_base_uT = lab + truth_.ambient_error_uT;
  } else if (params.ambient_sigma_uT > 0) {
    truth_.ambient_error_uT = draw_ambient_error(params.ambient_sigma_uT, more);
    truth_.ambient_offset_uT += truth_.ambient_error_uT;
    truth_.ambient_base_uT += truth_.ambient_error_uT;
  }
  truth_.ambient_steps = draw_ambient_steps(start_s, params.ambient_step_horizon_h * 3600,
                                            params.ambient_step_rate_per_h, params.ambient_step_uT, more);
  truth_.ambient_random_walk_uT_per_sqrt_h = params.ambient_random_walk_uT_per_sqrt_h;
  truth_.mains_pickup_uT = params.mains_pickup_uT;
  truth_.mains_hz = params.mains_hz;
  for (int k = 0; k < 3; ++k) truth_.mains_phase_rad(k) = phase(more);
  truth_.eddy_fraction = params.eddy_fraction;
  truth_.eddy_tau_s = params.eddy_tau_s;
  truth_.supply_ripple_A = params.supply_ripple_A;
  truth_.supply_ripple_hz = params.supply_ripple_hz;
  truth_.supply_noise_A = params.supply_noise_A;
  truth_.geometry = params.geometry;
  for (std::size_t i = 0; i < 3; ++i) {
    auto& s = truth_.supplies[i];
    // Drawn from the profile's figure in any case (the generator's later draws stay as they are); a stated
    // cage's own figure replaces it, so that its statement is honest in simulation.
    s.polarity_offset_A = params.supply_polarity_offset_error_A * gauss(more);
    if (stated)
      s.polarity_offset_A = cage.uncertainty->current_polarity_offset_sigma_A(static_cast<int>(i)) * gauss(statement);
    s.readback_gain = 1 + params.readback_gain_error_relative * gauss(more);
    s.readback_offset_A = params.readback_offset_error_A * gauss(more);
    s.ripple_phase_rad = phase(more);
  }
  // The auxiliary supplies draw from a generator of their own: the coils' draws stay as they were without them.
  std::mt19937_64 auxiliary(params.seed ^ 0xA0C5EEDull);
  for (std::size_t k = 0; k < cage.auxiliary.size(); ++k) {
    const AuxiliaryConfig& x = cage.auxiliary[k];
    if (x.driver != AuxiliaryDriver::modbus_supply) continue;
    SupplyTruth s;
    s.gain = 1 + params.supply_gain_error_relative * gauss(auxiliary);
    s.offset_A = params.supply_offset_error_A * gauss(auxiliary);
    s.resistance_ohm = x.supply.coil_resistance_ohm * (1 + params.coil_resistance_error_relative * gauss(auxiliary));
    s.inductance_H = x.supply.coil_inductance_H.value_or(1e-3);  // a CubeSat torquer rod's order
    s.polarity_offset_A = params.supply_polarity_offset_error_A * gauss(auxiliary);
    s.readback_gain = 1 + params.readback_gain_error_relative * gauss(auxiliary);
    s.readback_offset_A = params.readback_offset_error_A * gauss(auxiliary);
    s.ripple_phase_rad = phase(auxiliary);
    truth_.auxiliary_supplies.push_back(s);
    AxisState a;
    a.polarity = x.supply.polarity;
    a.relays = x.supply.relays;
    a.bipolar = x.supply.profile.signed_current;
    a.circuit = x.supply.polarity == PolarityMethod::relay ? Circuit::open : Circuit::positive;
    a.history.push_back({start_s, 0, 0, s.tau_s(), false});
    axes_.push_back(std::move(a));
    auxiliary_of_supply_.push_back(static_cast<int>(k));
  }
  std::size_t relay_count = 0;  // the highest relay number any axis uses, plus one
  for (const auto& a : axes_)
    if (a.relays)
      for (const int r : {a.relays->positive[0], a.relays->positive[1], a.relays->negative[0], a.relays->negative[1]})
        relay_count = std::max(relay_count, static_cast<std::size_t>(r) + 1);
  relays_.assign(relay_count, false);
}

double CagePhysics::current_at(const AxisState& a, double t_s) const {
  const Segment* seg = &a.history.front();
  for (auto it = a.history.rbegin(); it != a.history.rend(); ++it)
    if (it->t0 <= t_s) {
      seg = &*it;
      break;
    }
  if (t_s <= seg->t0) return seg->i0;
  return seg->target + (seg->i0 - seg->target) * std::exp(-(t_s - seg->t0) / seg->tau);
}

double CagePhysics::supply_disturbance_A(int axis, double t_s) const {
  if (truth_.supply_ripple_A <= 0 && truth_.supply_noise_A <= 0) return 0;
  const AxisState& a = axes_[static_cast<std::size_t>(axis)];
  const Segment* seg = &a.history.front();
  for (auto it = a.history.rbegin(); it != a.history.rend(); ++it)
    if (it->t0 <= t_s) {
      seg = &*it;
      break;
    }
  if (!seg->driven) return 0;
  const SupplyTruth& s = supply_truth(axis);
  double d =
      truth_.supply_ripple_A * std::sin(2 * std::numbers::pi * truth_.supply_ripple_hz * t_s + s.ripple_phase_rad);
  if (truth_.supply_noise_A > 0)
    d += truth_.supply_noise_A * hashed_gauss(truth_.seed * 3 + static_cast<std::uint64_t>(axis),
                                              static_cast<std::int64_t>(std::floor(t_s * 1e4)));
  return d;
}

double CagePhysics::eddy_A(const AxisState& a, double t_s) const {
  if (truth_.eddy_fraction <= 0) return 0;
  // Every step of the supply's target induces eddy currents in the frame that oppose it and decay with their
  // own time constant; only the recent steps still matter.
  double e = 0;
  double previous_target = 0;
  for (auto it = a.history.rbegin(); it != a.history.rend(); ++it) {
    if (it->t0 > t_s) continue;
    const double age = t_s - it->t0;
    if (age > 30 * truth_.eddy_tau_s) break;
    auto older = std::next(it);
    previous_target = older != a.history.rend() ? older->target : 0.0;
    e -= truth_.eddy_fraction * (it->target - previous_target) * std::exp(-age / truth_.eddy_tau_s);
  }
  return e;
}

void CagePhysics::log(SimEvent e) {
  if (events_.size() < max_events) events_.push_back(std::move(e));
}

void CagePhysics::recompute(int axis, double t_s) {
  AxisState& a = axes_[static_cast<std::size_t>(axis)];
  const SupplyTruth& s = supply_truth(axis);
  const double i_now = current_at(a, t_s);
  double tau = s.tau_s();
  double target = 0;
  bool driven = false;
  auto trip = [&](Protection why) {
    a.protection = why;
    a.output = false;
    ++stats_.trips;
    log({t_s, axis, "trip", a.i_set, a.v_set, false, i_now, a.circuit});
  };
  if (a.output && a.protection == Protection::none) {
    if (a.circuit == Circuit::shorted) {
      trip(Protection::ocp);  // shoot-through: the supply runs into its current limit into a short and trips
    } else if (a.circuit == Circuit::positive || a.circuit == Circuit::negative) {
      double sign = a.circuit == Circuit::positive ? 1.0 : -1.0;
      if (a.bipolar && a.i_set < 0) sign = -sign;
      const double offset = s.offset_A + (sign < 0 ? s.polarity_offset_A : 0.0);
      const double by_current = std::max(0.0, std::abs(a.i_set) * s.gain + offset);
      const double by_voltage = a.v_set / s.resistance_ohm;
      const double magnitude = std::min(by_current, by_voltage);
      if (magnitude > a.ocp_A)
        trip(Protection::ocp);
      else if (magnitude * s.resistance_ohm > a.ovp_V)
        trip(Protection::ovp);
      else {
        target = sign * magnitude;
        driven = true;
      }
    }
  }
  if (a.circuit == Circuit::open) tau /= 50;  // an interrupted inductor current dies in an arc, fast
  a.history.push_back({t_s, i_now, target, tau, driven});
  while (a.history.size() > max_segments) a.history.pop_front();
  if (axis >= first_auxiliary_supply && listener_)
    listener_(auxiliary_of_supply_[static_cast<std::size_t>(axis - first_auxiliary_supply)], target);
}

const SupplyTruth& CagePhysics::supply_truth(int index) const {
  if (index < first_auxiliary_supply) return truth_.supplies[static_cast<std::size_t>(index)];
  return truth_.auxiliary_supplies[static_cast<std::size_t>(index - first_auxiliary_supply)];
}

void CagePhysics::set_auxiliary_listener(AuxiliaryListener listener) {
  std::lock_guard lock(mutex_);
  listener_ = std::move(listener);
}

double CagePhysics::auxiliary_current_A(int k, double t_s) const {
  std::lock_guard lock(mutex_);
  for (std::size_t j = 0; j < auxiliary_of_supply_.size(); ++j)
    if (auxiliary_of_supply_[j] == k) {
      const int index = first_auxiliary_supply + static_cast<int>(j);
      return current_at(axes_[static_cast<std::size_t>(index)], t_s) + supply_disturbance_A(index, t_s);
    }
  return 0;  // a command channel's: not the simulator's
}

void CagePhysics::set_supply(int axis, double t_s, double voltage_set_V, double current_set_A, bool output) {
  std::lock_guard lock(mutex_);
  AxisState& a = axes_[static_cast<std::size_t>(axis)];
  const bool changed_point = a.v_set != voltage_set_V || a.i_set != current_set_A;
  const bool changed_output = a.output != output;
  if (output && !a.output) a.protection = Protection::none;  // switching on again clears a trip
  a.v_set = voltage_set_V;
  a.i_set = current_set_A;
  a.output = output;
  recompute(axis, t_s);
  if (changed_point || changed_output)
    log({t_s, axis, changed_output ? "output" : "set_point", a.i_set, a.v_set, a.output, current_at(a, t_s),
         a.circuit});
}

void CagePhysics::set_protection_limits(int axis, double t_s, double ovp_V, double ocp_A) {
  std::lock_guard lock(mutex_);
  AxisState& a = axes_[static_cast<std::size_t>(axis)];
  a.ovp_V = ovp_V;
  a.ocp_A = ocp_A;
  recompute(axis, t_s);
}

void CagePhysics::trip(int axis, double t_s, Protection why) {
  std::lock_guard lock(mutex_);
  AxisState& a = axes_[static_cast<std::size_t>(axis)];
  a.protection = why;
  a.output = false;
  ++stats_.trips;
  log({t_s, axis, "trip", a.i_set, a.v_set, false, current_at(a, t_s), a.circuit});
  recompute(axis, t_s);
}

void CagePhysics::set_relays(double t_s, const std::vector<bool>& closed) {
  std::lock_guard lock(mutex_);
  auto at = [&](int r) { return r < static_cast<int>(closed.size()) && closed[static_cast<std::size_t>(r)]; };
  for (std::size_t i = 0; i < axes_.size(); ++i) {
    AxisState& a = axes_[i];
    if (!a.relays) continue;
    const bool pos = at(a.relays->positive[0]) && at(a.relays->positive[1]);
    const bool neg = at(a.relays->negative[0]) && at(a.relays->negative[1]);
    const Circuit c = pos && neg ? Circuit::shorted
                      : pos      ? Circuit::positive
                      : neg      ? Circuit::negative
                                 : Circuit::open;
    if (c == a.circuit) continue;
    const double i_now = current_at(a, t_s);
    if (std::abs(i_now) > hot_switch_threshold_A) {
      ++stats_.hot_switches;
      log({t_s, static_cast<int>(i), "hot_switch", a.i_set, a.v_set, a.output, i_now, c});
    }
    if (c == Circuit::shorted) {
      ++stats_.both_pairs_closed;
      log({t_s, static_cast<int>(i), "short", a.i_set, a.v_set, a.output, i_now, c});
    }
    a.circuit = c;
    recompute(static_cast<int>(i), t_s);
    log({t_s, static_cast<int>(i), "relays", a.i_set, a.v_set, a.output, i_now, c});
  }
  relays_ = closed;
}

SupplyMeasurement CagePhysics::measure(int axis, double t_s) const {
  std::lock_guard lock(mutex_);
  const AxisState& a = axes_[static_cast<std::size_t>(axis)];
  const SupplyTruth& s = supply_truth(axis);
  SupplyMeasurement m;
  m.output = a.output;
  m.protection = a.protection;
  if (!a.output || a.protection != Protection::none) return m;
  if (a.circuit == Circuit::open) {
    m.voltage_out_V = a.v_set;  // no load: the supply sits at its voltage set point
    return m;
  }
  const double i = current_at(a, t_s) + supply_disturbance_A(axis, t_s);
  m.current_out_A = a.bipolar ? i : std::abs(i);
  m.voltage_out_V = std::min(std::abs(i) * s.resistance_ohm, a.v_set);
  m.cc = std::abs(a.i_set) * s.gain * s.resistance_ohm < a.v_set;
  return m;
}

Eigen::Vector3d CagePhysics::coil_currents_A(double t_s) const {
  std::lock_guard lock(mutex_);
  Eigen::Vector3d i;
  for (int k = 0; k < 3; ++k)
    i(k) = current_at(axes_[static_cast<std::size_t>(k)], t_s) + supply_disturbance_A(k, t_s);
  return i;
}

Eigen::Vector3d CagePhysics::field_currents_A(double t_s) const {
  Eigen::Vector3d i = coil_currents_A(t_s);
  if (truth_.eddy_fraction > 0) {
    std::lock_guard lock(mutex_);
    for (int k = 0; k < 3; ++k) i(k) += eddy_A(axes_[static_cast<std::size_t>(k)], t_s);
  }
  return i;
}

Eigen::Vector3d CagePhysics::true_field_uT(double t_s) const {
  return true_field_uT(t_s, truth_.coil_matrix_uT_per_A);
}

Eigen::Vector3d CagePhysics::true_field_uT(double t_s, const Eigen::Matrix3d& coil_matrix) const {
  const Eigen::Vector3d i = field_currents_A(t_s);
  Eigen::Vector3d b = coil_matrix * i + truth_.ambient_uT(t_s);
  if (walk_.enabled()) b += walk_.at(t_s);
  return b;
}

Eigen::Matrix3d CagePhysics::coil_matrix_at(const Eigen::Vector3d& position_m) const {
  if (!truth_.geometry) return truth_.coil_matrix_uT_per_A;
  return sim::coil_matrix_at(truth_.coil_matrix_uT_per_A, *truth_.geometry, position_m);
}

PhysicsStats CagePhysics::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

std::vector<SimEvent> CagePhysics::events() const {
  std::lock_guard lock(mutex_);
  return events_;
}

Circuit CagePhysics::circuit(int axis) const {
  std::lock_guard lock(mutex_);
  return axes_[static_cast<std::size_t>(axis)].circuit;
}

}  // namespace hh::cage::sim
