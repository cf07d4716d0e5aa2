// SPDX-License-Identifier: MIT
#include "runner/rig.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "cage/sim/simulated_cage.hpp"
#include "cage/sim/true_cage.hpp"
#include "common/eigen_json.hpp"
#include "common/errors.hpp"
#include "runner/sim_disturbances.hpp"
#include "sensors/hidapi_device.hpp"
#include "sensors/i2c_dev_bus.hpp"
#include "sensors/mcp2221_bridge.hpp"
#include "sensors/mmc5983_driver.hpp"
#include "sensors/rm3100_driver.hpp"
#include "sensors/sim/chip_truth.hpp"
#include "sensors/sim/sim_bench.hpp"

namespace hh::runner {

Rig::~Rig() {
  sensors_.clear();
  sim_bench_.reset();
  lab_bus_.reset();
  cage_.reset();  // de-energises, over Modbus, while the simulated supplies still answer
  sim_cage_.reset();
}

std::unique_ptr<Rig> Rig::simulated(const RigSpec& spec, const SimOptions& options, cage::EventSink sink) {
  std::unique_ptr<Rig> rig(new Rig);
  if (options.realtime)
    rig->clock_ = std::make_unique<SteadyClock>();
  else
    rig->clock_ = std::make_unique<VirtualClock>(options.start_time_s);
  sensors::sim::SensorSimConfig sensors = options.config.sensors;
  if (options.seed) sensors::sim::apply_seed(sensors, *options.seed);
  sensors::Mcp2221Options bridge;
  bridge.i2c_speed_hz = spec.bus.i2c_speed_hz;
  if (spec.cage) {
    cage::sim::SimParameters params = options.config.cage;
    if (options.seed) params.seed = *options.seed;
    rig->sim_cage_ = std::make_unique<cage::sim::SimulatedCage>(*spec.cage, params, *rig->clock_);
    rig->cage_ =
        std::make_unique<cage::Cage>(rig->sim_cage_->client_config(*spec.cage), *rig->clock_, std::move(sink));
    // The chips sense the simulated cage's true field. Both are on the bus unless the simulation config leaves
    // one out; a sensor the spec reads but the bus lacks is refused below, as it would be in the lab.
    const cage::sim::SimulatedCage* sim = rig->sim_cage_.get();
    sensors::sim::SimBench::FieldAtPosition field_at(
        [sim](const Eigen::Vector3d& position_m) { return sensors::sim::FieldSource(sim->field_at(position_m)); });
    // The satellite's own sources, driven by the cage's auxiliary supplies, add their field at each chip.
    rig->disturbance_board_ =
        couple_disturbances(*spec.cage, options.config.disturbances, options.config.file, *rig->sim_cage_);
    if (rig->disturbance_board_) field_at = rig->disturbance_board_->wrap(std::move(field_at));
    rig->sim_bench_ = std::make_unique<sensors::sim::SimBench>(sensors, *rig->clock_, field_at, bridge);
  } else {
    if (!options.config.disturbances.empty())
      throw InputError(fmt::format("{}: [disturbance] needs a cage whose [auxiliary] supplies drive it",
                                   options.config.file.empty() ? "the simulation config" : options.config.file));
    rig->sim_bench_ = std::make_unique<sensors::sim::SimBench>(
        sensors, *rig->clock_, sensors::sim::make_field_source(sensors.field), bridge);
  }
  rig->add_sensors(rig->sim_bench_->bus(), spec, options.refuse_absent_sensors);
  if (rig->sim_cage_)
    for (const auto& s : rig->sim_bench_->truth())
      rig->sensor_field_.emplace(s.sensor, rig->sim_cage_->field_at(s.position_m));
  return rig;
}

std::unique_ptr<Rig> Rig::lab(const RigSpec& spec, cage::EventSink sink) {
  std::unique_ptr<Rig> rig(new Rig);
  rig->clock_ = std::make_unique<SteadyClock>();
  if (spec.cage) rig->cage_ = std::make_unique<cage::Cage>(*spec.cage, *rig->clock_, std::move(sink));
  if (spec.bus.kind == BusSpec::Kind::i2c_dev) {
    rig->lab_bus_ = std::make_unique<sensors::I2cDevBus>(spec.bus.i2c_dev);
  } else {
    sensors::Mcp2221Options bridge;
    bridge.i2c_speed_hz = spec.bus.i2c_speed_hz;
    const auto info = sensors::choose_mcp2221_bridge(sensors::list_mcp2221_bridges(), spec.bus.bridge);
    rig->lab_bus_ = std::make_unique<sensors::Mcp2221Bridge>(sensors::open_hidapi_device(info), *rig->clock_, bridge);
  }
  rig->add_sensors(*rig->lab_bus_, spec, false);
  return rig;
}

cage::Cage& Rig::cage() {
  if (!cage_) throw std::logic_error("this rig has no cage (built from a spec without one)");
  return *cage_;
}

void Rig::add_sensors(sensors::I2cBus& bus, const RigSpec& spec, bool refuse_absent) {
  bus_description_ = bus.description();
  for (const auto& settings : spec.sensors) {
    const sensors::SensorKind kind = sensors::kind_of(settings);
    const std::string name(to_string(kind));
    if (sensors_.count(name)) throw std::logic_error("a rig spec names the " + name + " twice");
    std::unique_ptr<sensors::Magnetometer> driver;
    if (kind == sensors::SensorKind::rm3100) {
      if (refuse_absent && sim_bench_ && !sim_bench_->rm3100())
        throw InputError(
            fmt::format("{} reads the rm3100 but the simulation config leaves it off the bus "
                        "([rm3100] present = false)",
                        spec.requested_by));
      driver = std::make_unique<sensors::Rm3100Driver>(bus, *clock_, std::get<sensors::Rm3100Settings>(settings));
    } else {
      if (refuse_absent && sim_bench_ && !sim_bench_->mmc5983())
        throw InputError(
            fmt::format("{} reads the mmc5983 but the simulation config leaves it off the "
                        "bus ([mmc5983] present = false)",
                        spec.requested_by));
      driver = std::make_unique<sensors::Mmc5983Driver>(bus, *clock_, std::get<sensors::Mmc5983Settings>(settings));
    }
    // Initialised in the spec's order, each as soon as it exists: the first chip to fail is the first named.
    if (spec.initialise_sensors) driver->initialise();
    sensors_.emplace(name, std::move(driver));
  }
}

void Rig::initialise_sensors() {
  for (auto& [name, driver] : sensors_) driver->initialise();
}

std::vector<sensors::sim::ChipTruth> Rig::simulated_sensor_truth() const {
  return sim_bench_ ? sim_bench_->truth() : std::vector<sensors::sim::ChipTruth>{};
}

Eigen::Vector3d Rig::true_field_uT(double t_s) const {
  return sim_cage_ ? sim_cage_->true_field_uT(t_s) : Eigen::Vector3d::Constant(std::nan(""));
}

Eigen::Vector3d Rig::true_field_uT(double t_s, SensorKind sensor) const {
  const auto at = sensor_field_.find(sensor);
  if (!sim_cage_ || at == sensor_field_.end()) return true_field_uT(t_s);
  return at->second(t_s);
}

Eigen::Vector3d Rig::simulated_coil_currents_A() const {
  return sim_cage_ ? sim_cage_->true_coil_currents_A(clock_->now_s()) : Eigen::Vector3d::Constant(std::nan(""));
}

bool Rig::simulated_output_on() const {
  if (!sim_cage_) return false;
  for (int axis = 0; axis < 3; ++axis)
    if (sim_cage_->supply_state(axis).output) return true;
  return false;
}

store::SimTruth Rig::truth() const {
  store::SimTruth out;
  if (!sim_cage_) return out;
  const auto& t = sim_cage_->truth();
  store::CageTruth& c = out.cage.emplace();
  c.seed = t.seed;
  c.coil_matrix_uT_per_A = t.coil_matrix_uT_per_A;
  c.ambient_base_uT = t.ambient_base_uT;
  c.ambient_offset_uT = t.ambient_offset_uT;
  c.ambient_drift_amplitude_uT = t.ambient_drift_amplitude_uT;
  c.ambient_drift_period_s = t.ambient_drift_period_s;
  c.supply_gain = {t.supplies[0].gain, t.supplies[1].gain, t.supplies[2].gain};
  // What the harness believes: the scoring compares the sensor as seen through this.
  c.configured_coil_matrix_uT_per_A = cage_->config().coil_matrix_uT_per_A;
  c.configured_ambient_uT = cage_->config().ambient_uT();
  // The imperfections beyond the linear model (zero or absent in the ideal simulation).
  nlohmann::json& d = c.details;
  d["ambient_error_uT"] = json_of(t.ambient_error_uT);
  d["ambient_steps"] = nlohmann::json::array();
  for (const auto& step : t.ambient_steps)
    d["ambient_steps"].push_back({{"t_s", step.t_s}, {"delta_uT", json_of(step.delta_uT)}});
  d["ambient_random_walk_uT_per_sqrt_h"] = t.ambient_random_walk_uT_per_sqrt_h;
  d["mains_pickup_uT"] = t.mains_pickup_uT;
  d["mains_hz"] = t.mains_hz;
  d["eddy_fraction"] = t.eddy_fraction;
  d["eddy_tau_s"] = t.eddy_tau_s;
  d["truth_scale"] = json_of(t.truth_scale);
  d["coil_axis_angles_deg"] = json_of(cage::sim::axis_angles_deg(t.coil_matrix_uT_per_A));
  d["supply_ripple_A"] = t.supply_ripple_A;
  d["supply_ripple_hz"] = t.supply_ripple_hz;
  d["supply_noise_A"] = t.supply_noise_A;
  d["supplies"] = nlohmann::json::array();
  for (const auto& s : t.supplies)
    d["supplies"].push_back({{"gain", s.gain},
                             {"offset_A", s.offset_A},
                             {"negative_polarity_extra_offset_A", s.polarity_offset_A},
                             {"readback_gain", s.readback_gain},
                             {"readback_offset_A", s.readback_offset_A},
                             {"resistance_ohm", s.resistance_ohm},
                             {"inductance_H", s.inductance_H}});
  for (const auto& s : sim_bench_->truth()) {
    store::SensorTruth& r = out.sensors.emplace_back();
    r.name = std::string(to_string(s.sensor));
    r.address = s.address;
    r.seed = s.seed;
    r.sensor_from_cage = s.sensor_from_cage;
    r.soft_iron = s.soft_iron;
    r.hard_iron_uT = s.hard_iron_uT;
    r.K = s.K;
    r.b_uT = s.b_uT;
    r.noise_uT_rms = s.noise_uT_rms;
    r.lsb_uT = s.lsb_uT;
    r.saturation_uT = s.saturation_uT;
    r.bridge_offset_uT = s.bridge_offset_uT;
    r.offset_tempco_uT_per_C = s.offset_tempco_uT_per_C;
    r.temperature_C = s.temperature_C;
    r.fault = s.fault;
    r.fault_from_s = s.fault_from_s;
    // The per-sample noise a calibrated reading carries: the chip's noise and its quantisation (LSB²/12),
    // averaged over the axes. Scores are judged against this.
    double sum = 0;
    for (int k = 0; k < 3; ++k) sum += s.noise_uT_rms[k] * s.noise_uT_rms[k] + s.lsb_uT[k] * s.lsb_uT[k] / 12;
    // A SET/RESET sample is the half-difference of two independent readings: √2 less noise.
    const auto it = sensors_.find(r.name);
    const bool pairs = it != sensors_.end() &&
                       std::holds_alternative<sensors::Mmc5983Settings>(it->second->settings()) &&
                       std::get<sensors::Mmc5983Settings>(it->second->settings()).set_reset;
    r.noise_uT = std::sqrt(sum / 3 / (pairs ? 2.0 : 1.0));
    // The simulator's further draws, and the coil matrix at this sensor's position (equal to the centre's
    // without a coil geometry).
    r.details = nlohmann::json(s);
    r.details["coil_matrix_at_sensor_uT_per_A"] = json_of(sim_cage_->coil_matrix_at(s.position_m));
  }
  return out;
}

}  // namespace hh::runner
