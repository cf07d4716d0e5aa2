// SPDX-License-Identifier: MIT
#pragma once
// The simulated cage: the supplies and the relay board of a cage configuration as real Modbus servers
// (cage/sim/modbus_server.hpp) over the physics of cage/sim/cage_physics.hpp, with fault injection. Serves,
// on a background thread, the units a TCP-to-RS-485 gateway would: X, Y, Z supplies = unit ids 1, 2, 3 and
// the relay board = unit id 10, the cage file's auxiliary supplies ([auxiliary.NAME]) = unit ids 20, 21, ... in
// file order, on loopback TCP (an ephemeral port by default) and/or a pty pair (RTU).
//
// In-process use (tests, `harness run --sim`, `harness characterize --reference sim`): build it from the
// cage config and the shared Clock, then drive a Cage built from client_config(), which points the
// configuration's connections here. true_field_uT() gives the sensor simulator the field at any instant.
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cage/cage_config.hpp"
#include "cage/sim/cage_physics.hpp"
#include "cage/sim/faults.hpp"
#include "cage/sim/modbus_server.hpp"
#include "cage/sim/sim_parameters.hpp"
#include "cage/sim/unit_models.hpp"
#include "common/clock.hpp"

namespace hh::cage::sim {

inline constexpr int unit_x = 1;
inline constexpr int unit_y = 2;
inline constexpr int unit_z = 3;
inline constexpr int unit_relay_board = 10;
inline constexpr int unit_first_auxiliary = 20;  // [auxiliary.NAME] channels, in file order

struct ServeOptions {
  bool tcp = true;
  std::string tcp_host = "127.0.0.1";
  int tcp_port = 0;           // 0: ephemeral
  bool loopback_only = true;  // refuse a tcp_host that resolves outside 127.0.0.0/8 (ServerOptions)
  bool rtu = false;
  // RTU: a stable path (symlink) to the pty, re-pointed when a drop_connection fault makes the port vanish and
  // come back. Empty: a link in a private temporary directory.
  std::filesystem::path rtu_link;
};

struct UnitStats {
  std::uint64_t requests = 0;
  std::map<std::string, std::uint64_t> faults;  // fault kind -> requests it affected
};

struct SimStats {
  std::map<int, UnitStats> units;  // by unit id
  PhysicsStats physics;
};

class SimulatedCage {
 public:
  // Throws hh::InputError when the configuration cannot be simulated (more than one relay board; an ambient
  // from the model without lab_field_uT in the parameters).
  SimulatedCage(const CageConfig& cage, const SimParameters& params, Clock& clock, ServeOptions serve = {},
                const std::vector<FaultSpec>& faults = {});
  ~SimulatedCage();
  SimulatedCage(const SimulatedCage&) = delete;
  SimulatedCage& operator=(const SimulatedCage&) = delete;

  [[nodiscard]] int tcp_port() const { return server_->tcp_port(); }
  [[nodiscard]] std::string rtu_device() const { return server_->rtu_device(); }
  [[nodiscard]] std::string rtu_link() const { return server_->rtu_link(); }
  // RTU: the silence before each request that followed a reply (real time, s): the inter-frame gap kept.
  [[nodiscard]] std::vector<double> rtu_request_gaps_s() const { return server_->rtu_request_gaps_s(); }
  // A copy of `cage` whose connections point at this simulator (TCP, or RTU when rtu is true).
  [[nodiscard]] CageConfig client_config(const CageConfig& cage, bool rtu = false) const;

  // The true field in the cage (µT, cage frame) at Clock time t_s. Thread-safe.
  [[nodiscard]] Eigen::Vector3d true_field_uT(double t_s) const { return physics_.true_field_uT(t_s); }
  // The true field at a sensor's position (m, cage frame, from the centre) as a function of Clock time; the
  // coil matrix there is computed once. Thread-safe; the function must not outlive this object.
  [[nodiscard]] std::function<Eigen::Vector3d(double)> field_at(const Eigen::Vector3d& position_m) const {
    return [this, m = physics_.coil_matrix_at(position_m)](double t_s) { return physics_.true_field_uT(t_s, m); };
  }
  [[nodiscard]] Eigen::Matrix3d coil_matrix_at(const Eigen::Vector3d& position_m) const {
    return physics_.coil_matrix_at(position_m);
  }
  [[nodiscard]] Eigen::Vector3d true_coil_currents_A(double t_s) const { return physics_.coil_currents_A(t_s); }
  [[nodiscard]] const SimulatedCageTruth& truth() const { return physics_.truth(); }
  [[nodiscard]] const SimParameters& parameters() const { return params_; }
  [[nodiscard]] SimStats stats() const;
  [[nodiscard]] std::vector<SimEvent> events() const { return physics_.events(); }
  [[nodiscard]] Circuit circuit(int axis) const { return physics_.circuit(axis); }
  [[nodiscard]] SupplyMeasurement supply_state(int axis) const { return physics_.measure(axis, clock_.now_s()); }
  // Auxiliary supply k ([auxiliary.NAME] k, unit 20 + k): its state and its true current.
  [[nodiscard]] SupplyMeasurement auxiliary_state(int k) const {
    return physics_.measure(first_auxiliary_supply + k, clock_.now_s());
  }
  [[nodiscard]] double auxiliary_current_A(int k, double t_s) const { return physics_.auxiliary_current_A(k, t_s); }
  // Told every change of an auxiliary supply's current (CagePhysics::AuxiliaryListener): the simulated
  // satellite's sources (sensors/sim/disturbance_sources.hpp) follow it.
  void set_auxiliary_listener(CagePhysics::AuxiliaryListener listener) {
    physics_.set_auxiliary_listener(std::move(listener));
  }

  // Adds a fault while serving (thread-safe).
  void add_fault(const FaultSpec& fault);

 private:
  struct ActiveFault {
    FaultSpec spec;
    int unit = 0;
    std::uint64_t used = 0;
    bool done = false;
  };
  ReplyPlan handle(modbus_t* ctx, const Request& request);
  // The unit a fault's target names; hh::InputError for an auxiliary channel the cage file does not have.
  [[nodiscard]] int unit_of(const std::string& target) const;
  // The physics' supply index of a supply's unit (an axis, or an auxiliary supply).
  [[nodiscard]] static int supply_of_unit(int unit);

  SimParameters params_;
  Clock& clock_;
  CagePhysics physics_;
  std::map<int, std::unique_ptr<UnitModel>> units_;
  std::vector<std::string> auxiliary_names_;  // unit 20 + k serves auxiliary_names_[k]
  mutable std::mutex mutex_;                  // faults_ and stats_
  std::vector<ActiveFault> faults_;
  SimStats stats_;
  std::filesystem::path temp_dir_;
  std::unique_ptr<ModbusSimServer> server_;
};

}  // namespace hh::cage::sim
