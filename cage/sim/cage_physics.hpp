// SPDX-License-Identifier: MIT
#pragma once
// The physics of the simulated cage, evaluated against the shared Clock: each coil is a first-order L/R load
// behind a CC/CV supply (set point × true gain + offset, limited by V_set/R), switched by polarity relays;
// the field is the TRUE coil matrix times the coil currents plus the true ambient (configured + offset + slow
// drift, random walk, steps, mains pickup; cage/sim/true_cage.hpp) — with an eddy-current tail after every
// current step, and seen by each sensor through the coil matrix at its own position (cage/sim/coil_field.hpp)
// when the simulation gives the coil geometry. Relays switched under current, both pairs closed (a short: the supply
// trips OCP) and supply trips are counted and logged, so tests can prove the driver never does them. Thread-safe: the
// Modbus server thread changes the state while the sensor simulator and the campaign's truth record read the field.
#include <array>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cage/cage_config.hpp"
#include "cage/power_supply.hpp"
#include "cage/sim/sim_parameters.hpp"
#include "cage/sim/true_cage.hpp"

namespace hh::cage::sim {

struct SupplyTruth {
  double gain = 1;  // true output current = set × gain + offset
  double offset_A = 0;
  double resistance_ohm = 0;  // true coil resistance
  double inductance_H = 0;
  double polarity_offset_A = 0;  // added to the offset in the negative polarity only
  double readback_gain = 1;      // the supply's current read-back = true current × this + readback_offset_A
  double readback_offset_A = 0;
  double ripple_phase_rad = 0;
  [[nodiscard]] double tau_s() const { return inductance_H / resistance_ohm; }
};

// The simulated cage's true parameters while it runs (the run's record of them is store::CageTruth).
struct SimulatedCageTruth {
  std::uint64_t seed = 0;
  Eigen::Matrix3d coil_matrix_uT_per_A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d ambient_base_uT = Eigen::Vector3d::Zero();  // configured (or lab) ambient + offset
  Eigen::Vector3d ambient_offset_uT = Eigen::Vector3d::Zero();
  double ambient_drift_amplitude_uT = 0;
  double ambient_drift_period_s = 1;
  Eigen::Vector3d ambient_drift_phase_rad = Eigen::Vector3d::Zero();
  double start_s = 0;  // Clock time the drift is measured from
  std::array<SupplyTruth, 3> supplies;
  std::vector<SupplyTruth> auxiliary_supplies;  // the cage file's [auxiliary.NAME] supplies, in file order
  Eigen::Vector3d ambient_error_uT = Eigen::Vector3d::Zero();  // the per-seed draw (part of ambient_offset_uT)
  std::vector<SimulatedAmbientStep> ambient_steps;
  double ambient_random_walk_uT_per_sqrt_h = 0;
  double mains_pickup_uT = 0, mains_hz = 50;
  Eigen::Vector3d mains_phase_rad = Eigen::Vector3d::Zero();
  double eddy_fraction = 0, eddy_tau_s = 0;
  double supply_ripple_A = 0, supply_ripple_hz = 100, supply_noise_A = 0;
  Eigen::Vector3d truth_scale = Eigen::Vector3d::Ones();
  std::optional<CoilPairLayout> geometry;
  // The true ambient at a time (µT, cage frame), without the random walk (CagePhysics::random_walk_uT).
  [[nodiscard]] Eigen::Vector3d ambient_uT(double t_s) const;
};

enum class Circuit { positive, negative, open, shorted };

// One line of the simulator's log: set-point writes, outputs, relays, trips.
struct SimEvent {
  double time_s = 0;
  int axis = -1;     // 0..2, 3 + k for auxiliary supply k, or -1 for the relay board
  std::string what;  // "set_point", "output", "relays", "trip", "hot_switch", "short"
  double current_set_A = 0;
  double voltage_set_V = 0;
  bool output = false;
  double coil_current_A = 0;  // at that instant
  Circuit circuit = Circuit::open;
};

struct PhysicsStats {
  int hot_switches = 0;       // a relay changed the circuit of a coil carrying > 10 mA
  int both_pairs_closed = 0;  // an H-bridge had both pairs closed
  int trips = 0;
};

// The state a supply's measuring circuits see (true values, no noise).
struct SupplyMeasurement {
  double voltage_out_V = 0;
  double current_out_A = 0;  // through the supply: >= 0 unless the supply is bipolar
  bool cc = false;
  bool output = false;
  Protection protection = Protection::none;
};

// Supply indices: the axes 0, 1, 2, then the cage file's auxiliary supplies (3 + k for [auxiliary.NAME] k, a
// command channel's index unused). An auxiliary supply drives its load's L/R circuit as a coil's supply does but
// makes no cage field: its current goes to the listener (set_auxiliary_listener), the simulated satellite's
// torquer rods and loops, whose field each sensor sees at its own position.
inline constexpr int first_auxiliary_supply = 3;

class CagePhysics {
 public:
  CagePhysics(const CageConfig& cage, const SimParameters& params, double start_s);
  // Told (auxiliary index k, its true current's target in A) at every change of an auxiliary supply's circuit:
  // a torquer's L/R time constant (tens of µs) is far below any sample interval, so the target stands for the
  // current. Called under the physics' lock: it must not call back into it.
  using AuxiliaryListener = std::function<void(int k, double current_A)>;
  void set_auxiliary_listener(AuxiliaryListener listener);
  [[nodiscard]] int supply_count() const { return static_cast<int>(axes_.size()); }
  // Auxiliary supply k's true current (A, signed by its relays or a bipolar set point).
  [[nodiscard]] double auxiliary_current_A(int k, double t_s) const;
  // A supply's true parameters by supply index (an axis, or 3 + j for auxiliary supply j).
  [[nodiscard]] const SupplyTruth& supply_truth(int index) const;

  // A supply's state after a register write (current signed only for a bipolar supply).
  void set_supply(int axis, double t_s, double voltage_set_V, double current_set_A, bool output);
  void set_protection_limits(int axis, double t_s, double ovp_V, double ocp_A);
  void trip(int axis, double t_s, Protection why);
  // Relay states of the board (index = relay number).
  void set_relays(double t_s, const std::vector<bool>& closed);

  [[nodiscard]] SupplyMeasurement measure(int axis, double t_s) const;
  [[nodiscard]] Eigen::Vector3d coil_currents_A(double t_s) const;
  [[nodiscard]] Eigen::Vector3d true_field_uT(double t_s) const;
  // The true field at a sensor position (m, cage frame, from the centre): the coil matrix there
  // (coil_matrix_at) times the currents plus the ambient. Equal to true_field_uT without a coil geometry.
  [[nodiscard]] Eigen::Vector3d true_field_uT(double t_s, const Eigen::Matrix3d& coil_matrix) const;
  [[nodiscard]] Eigen::Matrix3d coil_matrix_at(const Eigen::Vector3d& position_m) const;
  [[nodiscard]] Eigen::Vector3d random_walk_uT(double t_s) const { return walk_.at(t_s); }
  // The currents' field-equivalent: the coil currents less the eddy currents' opposition to recent steps.
  [[nodiscard]] Eigen::Vector3d field_currents_A(double t_s) const;
  [[nodiscard]] const SimulatedCageTruth& truth() const { return truth_; }
  [[nodiscard]] PhysicsStats stats() const;
  [[nodiscard]] std::vector<SimEvent> events() const;
  [[nodiscard]] Circuit circuit(int axis) const;

 private:
  struct Segment {
    double t0 = 0, i0 = 0, target = 0, tau = 1;
    bool driven = false;  // output on into a closed circuit: ripple and noise ride on the current
  };
  struct AxisState {
    PolarityMethod polarity = PolarityMethod::none;
    std::optional<RelayPairs> relays;
    bool bipolar = false;
    double v_set = 0, i_set = 0;
    bool output = false;
    Protection protection = Protection::none;
    double ovp_V = 1e9, ocp_A = 1e9;
    Circuit circuit = Circuit::positive;
    std::deque<Segment> history;  // newest last
  };
  [[nodiscard]] double current_at(const AxisState& a, double t_s) const;
  [[nodiscard]] double supply_disturbance_A(int axis, double t_s) const;
  [[nodiscard]] double eddy_A(const AxisState& a, double t_s) const;
  void recompute(int axis, double t_s);
  void log(SimEvent e);

  mutable std::mutex mutex_;
  SimulatedCageTruth truth_;
  std::vector<AxisState> axes_;           // the axes, then the auxiliary supplies
  std::vector<int> auxiliary_of_supply_;  // supply index - 3 -> the [auxiliary] index k
  AuxiliaryListener listener_;
  std::vector<bool> relays_;
  PhysicsStats stats_;
  std::vector<SimEvent> events_;
  RandomWalk walk_;
};

}  // namespace hh::cage::sim
