#include "runner/rig.hpp"

#include <cmath>

#include <fmt/format.h>

#include "cage/sim/simulated_cage.hpp"
#include "common/errors.hpp"
#include "sensors/hidapi_device.hpp"
#include "sensors/i2c_dev_bus.hpp"
#include "sensors/mcp2221_bridge.hpp"
#include "sensors/mmc5983_driver.hpp"
#include "sensors/rm3100_driver.hpp"
#include "sensors/sim/sensor_truth.hpp"
#include "sensors/sim/sim_bench.hpp"

namespace hh::runner {
namespace {

nlohmann::json matrix_json(const Eigen::Matrix3d& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2)});
  return rows;
}
nlohmann::json vector_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

Rig::~Rig() {
  sensors_.clear();
  sim_bench_.reset();
  lab_bus_.reset();
  cage_.reset();  // de-energises, over Modbus, while the simulated supplies still answer
  sim_cage_.reset();
}

std::unique_ptr<Rig> Rig::simulated(const cage::CageConfig& cage_config, const scenarios::Scenario& scenario,
                                    const SimOptions& options, cage::EventSink sink) {
  std::unique_ptr<Rig> rig(new Rig);
  if (options.realtime)
    rig->clock_ = std::make_unique<SteadyClock>();
  else
    rig->clock_ = std::make_unique<VirtualClock>(options.start_time_s);
  cage::sim::SimParameters params = options.config.cage;
  params.seed = options.seed;
  rig->sim_cage_ = std::make_unique<cage::sim::SimulatedCage>(cage_config, params, *rig->clock_);
  rig->cage_ =
      std::make_unique<cage::Cage>(rig->sim_cage_->client_config(cage_config), *rig->clock_, std::move(sink));

  sensors::sim::SensorSimConfig sensors = options.config.sensors;
  sensors::sim::apply_seed(sensors, options.seed);
  // The chips sense the simulated cage's true field. Both are on the bus unless the simulation config leaves
  // one out; a sensor the scenario reads but the bus lacks is refused below, as it would be in the lab.
  const cage::sim::SimulatedCage* sim = rig->sim_cage_.get();
  rig->sim_bench_ = std::make_unique<sensors::sim::SimBench>(
      sensors, *rig->clock_, sensors::sim::SimBench::FieldAtPosition([sim](const Eigen::Vector3d& position_m) {
        return sensors::sim::FieldSource(sim->field_at(position_m));
      }));
  rig->add_sensors(rig->sim_bench_->bus(), scenario);
  return rig;
}

std::unique_ptr<Rig> Rig::lab(const cage::CageConfig& cage_config, const scenarios::Scenario& scenario,
                              cage::EventSink sink) {
  std::unique_ptr<Rig> rig(new Rig);
  rig->clock_ = std::make_unique<SteadyClock>();
  rig->cage_ = std::make_unique<cage::Cage>(cage_config, *rig->clock_, std::move(sink));
  if (scenario.bus.rfind("i2c-dev:", 0) == 0) {
    rig->lab_bus_ = std::make_unique<sensors::I2cDevBus>(scenario.bus.substr(8));
  } else {
    const auto info = sensors::choose_mcp2221_bridge(sensors::list_mcp2221_bridges(), scenario.bridge_serial);
    rig->lab_bus_ = std::make_unique<sensors::Mcp2221Bridge>(sensors::open_hidapi_device(info), *rig->clock_);
  }
  rig->add_sensors(*rig->lab_bus_, scenario);
  return rig;
}

void Rig::add_sensors(sensors::I2cBus& bus, const scenarios::Scenario& scenario) {
  for (const auto& plan : scenario.sensors) {
    std::unique_ptr<sensors::Magnetometer> driver;
    if (plan.name == "rm3100") {
      if (sim_bench_ && !sim_bench_->rm3100())
        throw InputError(
            fmt::format("{}: the scenario reads the rm3100 but the simulation config leaves it off the bus "
                        "([rm3100] present = false)",
                        scenario.file.string()));
      sensors::Rm3100Settings s;
      s.address = static_cast<std::uint8_t>(plan.address);
      s.cycle_count = {static_cast<std::uint16_t>(plan.cycle_count), static_cast<std::uint16_t>(plan.cycle_count),
                       static_cast<std::uint16_t>(plan.cycle_count)};
      driver = std::make_unique<sensors::Rm3100Driver>(bus, *clock_, s);
    } else {
      if (sim_bench_ && !sim_bench_->mmc5983())
        throw InputError(
            fmt::format("{}: the scenario reads the mmc5983 but the simulation config leaves it off the "
                        "bus ([mmc5983] present = false)",
                        scenario.file.string()));
      sensors::Mmc5983Settings s;
      s.bandwidth_hz = plan.bandwidth_Hz;
      s.set_reset = plan.set_reset;
      driver = std::make_unique<sensors::Mmc5983Driver>(bus, *clock_, s);
    }
    driver->initialise();
    sensors_.emplace(plan.name, std::move(driver));
  }
}

Eigen::Vector3d Rig::true_field_uT(double t_s) const {
  return sim_cage_ ? sim_cage_->true_field_uT(t_s) : Eigen::Vector3d::Constant(std::nan(""));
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

std::map<std::string, nlohmann::json> Rig::truth() const {
  std::map<std::string, nlohmann::json> out;
  if (!sim_cage_) return out;
  const auto& t = sim_cage_->truth();
  out["cage"] = {{"seed", t.seed},
                 {"coil_matrix_uT_per_A", matrix_json(t.coil_matrix_uT_per_A)},
                 {"ambient_base_uT", vector_json(t.ambient_base_uT)},
                 {"ambient_offset_uT", vector_json(t.ambient_offset_uT)},
                 {"ambient_drift_amplitude_uT", t.ambient_drift_amplitude_uT},
                 {"ambient_drift_period_s", t.ambient_drift_period_s},
                 {"supply_gain", {t.supplies[0].gain, t.supplies[1].gain, t.supplies[2].gain}},
                 // What the harness believes: the scoring compares the sensor as seen through this.
                 {"configured_coil_matrix_uT_per_A", matrix_json(cage_->config().coil_matrix_uT_per_A)},
                 {"configured_ambient_uT", vector_json(cage_->config().ambient_uT())}};
  // The imperfections beyond the linear model (zero or absent in the ideal simulation).
  nlohmann::json& c = out["cage"];
  c["ambient_error_uT"] = vector_json(t.ambient_error_uT);
  c["ambient_steps"] = nlohmann::json::array();
  for (const auto& step : t.ambient_steps)
    c["ambient_steps"].push_back({{"t_s", step.t_s}, {"delta_uT", vector_json(step.delta_uT)}});
  c["ambient_random_walk_uT_per_sqrt_h"] = t.ambient_random_walk_uT_per_sqrt_h;
  c["mains_pickup_uT"] = t.mains_pickup_uT;
  c["mains_hz"] = t.mains_hz;
  c["eddy_fraction"] = t.eddy_fraction;
  c["eddy_tau_s"] = t.eddy_tau_s;
  c["truth_scale"] = vector_json(t.truth_scale);
  c["coil_axis_angles_deg"] = vector_json(cage::sim::axis_angles_deg(t.coil_matrix_uT_per_A));
  c["supply_ripple_A"] = t.supply_ripple_A;
  c["supply_ripple_hz"] = t.supply_ripple_hz;
  c["supply_noise_A"] = t.supply_noise_A;
  c["supplies"] = nlohmann::json::array();
  for (const auto& s : t.supplies)
    c["supplies"].push_back({{"gain", s.gain},
                             {"offset_A", s.offset_A},
                             {"negative_polarity_extra_offset_A", s.polarity_offset_A},
                             {"readback_gain", s.readback_gain},
                             {"readback_offset_A", s.readback_offset_A},
                             {"resistance_ohm", s.resistance_ohm},
                             {"inductance_H", s.inductance_H}});
  for (const auto& s : sim_bench_->truth()) {
    nlohmann::json j = s;
    // The per-sample noise a calibrated reading carries: the chip's noise and its quantisation (LSB²/12),
    // averaged over the axes. Scores are judged against this.
    double sum = 0;
    for (int k = 0; k < 3; ++k) sum += s.noise_uT_rms[k] * s.noise_uT_rms[k] + s.lsb_uT[k] * s.lsb_uT[k] / 12;
    // A SET/RESET sample is the half-difference of two independent readings: √2 less noise.
    const auto it = sensors_.find(std::string(sensors::sensor_name(s.sensor)));
    const bool pairs = it != sensors_.end() &&
                       std::holds_alternative<sensors::Mmc5983Settings>(it->second->settings()) &&
                       std::get<sensors::Mmc5983Settings>(it->second->settings()).set_reset;
    j["noise_uT"] = std::sqrt(sum / 3 / (pairs ? 2.0 : 1.0));
    j["rotation"] = matrix_json(s.sensor_from_cage);
    // The coil matrix at this sensor's position (equal to the centre's without a coil geometry).
    j["coil_matrix_at_sensor_uT_per_A"] = matrix_json(sim_cage_->coil_matrix_at(s.position_m));
    out["sensor." + std::string(sensors::sensor_name(s.sensor))] = j;
  }
  return out;
}

}  // namespace hh::runner
