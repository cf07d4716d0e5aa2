#pragma once
// Everything a campaign talks to, real or simulated, behind one object: the clock, the cage (the safety
// owner), and the magnetometers on their bus. In simulation the cage's supplies are real Modbus servers on
// loopback TCP and the chips sit behind a simulated MCP2221A, so the campaign drives the very driver code
// a lab runs. Members are destroyed in reverse order: the sensors, then the Cage (which de-energises over
// Modbus), then the simulators it talks to, then the clock.
#include <map>
#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "cage/cage.hpp"
#include "common/clock.hpp"
#include "runner/campaign_sim_config.hpp"
#include "scenarios/scenario.hpp"
#include "sensors/magnetometer.hpp"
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
  CampaignSimConfig config;
  std::uint64_t seed = 1;
  bool realtime = false;    // wall-clock pacing instead of virtual time
  double start_time_s = 0;  // virtual time to start from (a resumed run continues its own timeline)
};

class Rig {
 public:
  // A simulated cage and bench built from the cage configuration and the simulation config.
  static std::unique_ptr<Rig> simulated(const cage::CageConfig& cage, const scenarios::Scenario& scenario,
                                        const SimOptions& options, cage::EventSink sink);
  // The lab: the supplies of the cage file, the scenario's bus (an MCP2221A by serial, or i2c-dev).
  static std::unique_ptr<Rig> lab(const cage::CageConfig& cage, const scenarios::Scenario& scenario,
                                  cage::EventSink sink);
  ~Rig();

  [[nodiscard]] Clock& clock() { return *clock_; }
  [[nodiscard]] cage::Cage& cage() { return *cage_; }
  // The campaign's sensors, initialised with the scenario's settings, in the scenario's order.
  [[nodiscard]] const std::map<std::string, std::unique_ptr<sensors::Magnetometer>>& sensors() const {
    return sensors_;
  }
  [[nodiscard]] bool is_simulated() const { return sim_cage_ != nullptr; }
  // The simulated cage (its truth, for comparisons), or nullptr in the lab.
  [[nodiscard]] const cage::sim::SimulatedCage* simulated_cage() const { return sim_cage_.get(); }
  // Simulation only: the true field in the cage at Clock time t (µT), and the simulator's truth (empty in the
  // lab).
  [[nodiscard]] Eigen::Vector3d true_field_uT(double t_s) const;
  [[nodiscard]] store::SimTruth truth() const;
  // Simulation only: the coil currents flowing now (A) and whether any supply output is on.
  [[nodiscard]] Eigen::Vector3d simulated_coil_currents_A() const;
  [[nodiscard]] bool simulated_output_on() const;

 private:
  Rig() = default;
  void add_sensors(sensors::I2cBus& bus, const scenarios::Scenario& scenario);

  std::unique_ptr<Clock> clock_;
  std::unique_ptr<cage::sim::SimulatedCage> sim_cage_;
  std::unique_ptr<cage::Cage> cage_;
  std::unique_ptr<sensors::sim::SimBench> sim_bench_;
  std::unique_ptr<sensors::I2cBus> lab_bus_;
  std::map<std::string, std::unique_ptr<sensors::Magnetometer>> sensors_;
};

}  // namespace hh::runner
