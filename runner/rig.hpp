// SPDX-License-Identifier: MIT
#pragma once
// Everything a campaign talks to, real or simulated, behind one object built from a RigSpec: the clock, the
// cage (the safety owner; absent when the spec has none), and the magnetometers on their bus. In simulation
// the cage's supplies are real Modbus servers on loopback TCP and the chips sit behind a simulated MCP2221A,
// so the campaign drives the very driver code a lab runs. Members are destroyed in reverse order: the
// sensors, then the Cage (which de-energises over Modbus), then the simulators it talks to, then the clock.
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "cage/cage.hpp"
#include "common/clock.hpp"
#include "runner/campaign_sim_config.hpp"
#include "runner/rig_spec.hpp"
#include "sensors/magnetometer.hpp"
#include "sensors/sim/chip_truth.hpp"
#include "store/sim_truth.hpp"

namespace hh::cage::sim {
class SimulatedCage;
}
namespace hh::sensors {
class I2cBus;
}
namespace hh::sensors::sim {
class SimBench;
}

namespace hh::runner {

struct SimOptions {
  CampaignSimConfig config;               // with a cage, its [field] is unused: the chips sense the simulated cage
  std::optional<std::uint64_t> seed = 1;  // seeds the cage and both chips; nullopt keeps the config's seeds
  bool realtime = false;                  // wall-clock pacing instead of virtual time
  double start_time_s = 0;                // virtual time to start from (a resumed run continues its own timeline)
  // A sensor the spec asks for but the simulation config leaves off the bus: refused (hh::InputError naming
  // spec.requested_by), or, when false, left to meet the silent address as a driver on a real bus would.
  bool refuse_absent_sensors = true;
};

class Rig {
 public:
  // The simulated twin of the spec: a simulated cage (when the spec has one) whose true field the chips
  // on a simulated MCP2221A sense; without a cage they sense the simulation config's [field].
  static std::unique_ptr<Rig> simulated(const RigSpec& spec, const SimOptions& options, cage::EventSink sink);
  // The lab: the supplies of the spec's cage, the spec's bus (an MCP2221A, or i2c-dev).
  static std::unique_ptr<Rig> lab(const RigSpec& spec, cage::EventSink sink);
  ~Rig();

  [[nodiscard]] Clock& clock() { return *clock_; }
  [[nodiscard]] bool has_cage() const { return cage_ != nullptr; }
  // The cage; a rig built without one throws std::logic_error (a bug in the caller).
  [[nodiscard]] cage::Cage& cage();
  // The spec's sensors by name (rm3100, mmc5983), initialised unless the spec said otherwise.
  [[nodiscard]] const std::map<std::string, std::unique_ptr<sensors::Magnetometer>>& sensors() const {
    return sensors_;
  }
  // The bus the sensors are on, as it describes itself: the MCP2221A and its serial number, or the i2c-dev device.
  [[nodiscard]] const std::string& bus_description() const { return bus_description_; }
  // Checks each chip's identity and applies its settings (for a spec built with initialise_sensors = false).
  void initialise_sensors();
  [[nodiscard]] bool is_simulated() const { return sim_cage_ != nullptr; }
  // The simulated cage (its truth, for comparisons), or nullptr in the lab.
  [[nodiscard]] const cage::sim::SimulatedCage* simulated_cage() const { return sim_cage_.get(); }
  // Simulation only: the true field in the cage at Clock time t (µT), and the simulator's truth (empty in the
  // lab).
  [[nodiscard]] Eigen::Vector3d true_field_uT(double t_s) const;
  // ... and at a simulated sensor's own position (the field that chip sees; the centre's for an unknown name).
  [[nodiscard]] Eigen::Vector3d true_field_uT(double t_s, SensorKind sensor) const;
  [[nodiscard]] store::SimTruth truth() const;
  // Simulation only: the coil currents flowing now (A) and whether any supply output is on.
  [[nodiscard]] Eigen::Vector3d simulated_coil_currents_A() const;
  [[nodiscard]] bool simulated_output_on() const;
  // Simulation only: the true parameters of every chip on the simulated bus (empty in the lab).
  [[nodiscard]] std::vector<sensors::sim::ChipTruth> simulated_sensor_truth() const;

 private:
  Rig() = default;
  void add_sensors(sensors::I2cBus& bus, const RigSpec& spec, bool refuse_absent);

  std::unique_ptr<Clock> clock_;
  // Before sim_cage_: the simulator's listener drives it until the simulator is gone.
  std::optional<sensors::sim::DisturbanceBoard> disturbance_board_;
  std::unique_ptr<cage::sim::SimulatedCage> sim_cage_;
  std::unique_ptr<cage::Cage> cage_;
  std::unique_ptr<sensors::sim::SimBench> sim_bench_;
  std::unique_ptr<sensors::I2cBus> lab_bus_;
  std::map<std::string, std::unique_ptr<sensors::Magnetometer>> sensors_;
  // Simulated chips: the true field at each one's position.
  std::map<SensorKind, std::function<Eigen::Vector3d(double)>> sensor_field_;
  std::string bus_description_;
};

}  // namespace hh::runner
