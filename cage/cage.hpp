// SPDX-License-Identifier: MIT
#pragma once
// The safety owner: the one object that may let the coils carry current (docs/architecture.md, "Safety").
//
// A Cage connects to the supplies and relay boards of a configuration, checks their models, takes them to a
// known de-energised state, and from then on is the only path to energise them. Every set point is checked
// against the configuration's limits before anything is written; polarity changes only at zero current
// (ramp down, output off, L/R decay, open all relays and read them back, close the new pair); currents ramp
// within the slew limit; a set point counts as reached once every read-back current has stayed within
// tolerance for the hold time. Every way out — de_energise(), the destructor, any exception from a method
// (bus failure, trip, settle timeout, hh::StopRequested from SIGINT/SIGTERM/SIGHUP) — ramps to zero within the slew
// limit, reads back that the coil current has followed to zero, switches the outputs off and opens the relays
// before the exception leaves.
//
// The cage file's auxiliary channels ([auxiliary.NAME], the satellite's own loads) are driven through the same
// owner (set_auxiliary): a supply channel with the axes' ramp (within its own slew limit), polarity switch at zero
// current and read-back checks, a command channel by its command; every way out above switches them off too (a
// supply channel ramped down, output off, relays opened; a command channel's safe_command run).
//
// All waiting goes through the Clock, so a campaign in hh::VirtualClock time runs the same code instantly.
// Not thread-safe: one thread owns a Cage (the safe stop runs the axes of different lines on threads of its own,
// and joins them before it returns).
#include <array>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "cage/cage_config.hpp"
#include "cage/cage_event.hpp"
#include "cage/cage_lock.hpp"
#include "cage/command_channel.hpp"
#include "cage/current_plan.hpp"
#include "cage/modbus_bus.hpp"
#include "cage/modbus_supply.hpp"
#include "cage/relay_board.hpp"
#include "common/clock.hpp"

namespace hh::cage {

struct AxisOutcome {
  std::string axis;                // "x"
  double current_commanded_A = 0;  // signed, as written (quantised)
  double voltage_commanded_V = 0;  // the compliance written
  double current_readback_A = 0;   // signed by the polarity in force
  int polarity_sign = 0;           // +1 / -1 (relay pair closed, or the supply's own sign), 0 open
  SupplyReadback readback;         // the last read of the settled supply
};

struct FieldResult {
  Eigen::Vector3d commanded_field_uT = Eigen::Vector3d::Zero();
  Eigen::Vector3d predicted_field_uT = Eigen::Vector3d::Zero();  // C·I_set + ambient: score against this
  Eigen::Vector3d currents_A = Eigen::Vector3d::Zero();          // commanded, signed, quantised
  Eigen::Vector3d readback_currents_A = Eigen::Vector3d::Zero();
  std::array<AxisOutcome, 3> axes;
  double started_s = 0;      // Clock time apply_* was called
  double commanded_s = 0;    // the last set-point write
  double settled_s = 0;      // the hold ended: the set point is usable from here
  double settle_time_s = 0;  // from the last write until every axis stayed within tolerance
  int settle_retries = 0;
  int polarity_switches = 0;
  std::uint64_t bus_retries = 0;  // Modbus retries during this set point
};

struct AuxiliaryOutcome {
  std::string channel;
  double level_set_A = 0;            // signed, as written (quantised to the supply's step); 0: off
  std::optional<double> readback_A;  // a supply's signed read-back, or what a command printed
  double settled_s = 0;              // Clock time the level was reached (held within tolerance)
};

class Cage {
 public:
  // Takes the cage's lock (cage/cage_lock.hpp: CageBusy, exit 2, when another process drives it), connects,
  // identifies every supply (a model that does not match its profile is refused with
  // hh::InputError), ramps down anything found energised, programs each supply's OVP/OCP a little above the
  // configured limits as a hardware backstop, and leaves everything off with the relays open.
  Cage(CageConfig config, Clock& clock, EventSink sink = {});
  ~Cage();
  Cage(const Cage&) = delete;
  Cage& operator=(const Cage&) = delete;

  // No hardware involved: the currents a field needs, checked against every limit (hh::InputError).
  [[nodiscard]] CurrentPlan check_field(const Eigen::Vector3d& commanded_field_uT) const;

  FieldResult apply_field(const Eigen::Vector3d& commanded_field_uT);
  FieldResult apply_currents(const Eigen::Vector3d& currents_A);

  // Keeps the present set point for duration_s (Clock time; infinity: until a stop request), reading the
  // supplies every poll_interval_s to catch trips and a lost bus; a read-back that stops moving is a warning
  // event. Returns normally after duration_s.
  void hold(double duration_s, double poll_interval_s = 1.0);
  // Reads every supply (no change of state).
  [[nodiscard]] std::array<SupplyReadback, 3> read_back();

  // Ramp to zero, outputs off, relays open. Throws hh::HardwareError naming what could not be switched off.
  void de_energise();
  // The same, recorded as a safe stop for `why` (a stop request, a failure) instead of a routine coils-off.
  void de_energise(const std::string& why);
  [[nodiscard]] bool may_be_energised() const;

  // Drives auxiliary channel `channel` to level_A (signed; 0 switches it off: ramped to zero, output off). A
  // supply channel ramps within its slew limit (through zero and a polarity switch when the sign changes) and
  // returns once its read-back has stayed within settle_tolerance_A for settle_hold_s. hh::InputError for an
  // unknown channel or a level beyond its max_current_A (nothing written); any failure or stop request runs the
  // safe stop (coils and channels) first, as apply_field does.
  AuxiliaryOutcome set_auxiliary(std::string_view channel, double level_A);

  [[nodiscard]] const CageConfig& config() const { return config_; }
  [[nodiscard]] const std::array<SupplyIdentity, 3>& identities() const { return identities_; }
  [[nodiscard]] BusStats bus_stats() const;

 private:
  struct Axis {
    const AxisConfig* config = nullptr;
    std::string label;  // "axis x", "auxiliary channel mtq_x": in messages
    double slew_A_per_s = 0;
    std::unique_ptr<ModbusSupply> supply;
    std::unique_ptr<PolarityRelays> relays;
    int sign = 0;          // polarity in force: +1/-1; 0 = relays open
    double current_A = 0;  // signed set point last written
    double voltage_V = 0;
    double last_write_s = -1e300;
    bool output_on = false;
    bool relays_maybe_closed = false;
  };

  FieldResult apply(const CurrentPlan& plan);
  void ramp_to(const Eigen::Vector3d& target_A);
  // One slew-limited step of `a` towards goal_A (cage/ramp.hpp); false when it is there. safe_stop: the wait
  // lasts its full time whatever signal arrives; otherwise a stop request ends it and throws before the write.
  bool ramp_axis(Axis& a, double goal_A, bool safe_stop);
  // Polls the supply of `a` (at a zero set point, output on) until its current is within the settle tolerance,
  // at most settle_timeout_s, waiting through stop requests. Returns "" then, or when the supply cannot be read;
  // else the message (also a fault event).
  std::string wait_for_zero_current(const Axis& a);
  void write_current(Axis& axis, double current_A);
  void switch_polarity(Axis& axis, int sign);
  void settle(const CurrentPlan& plan, FieldResult& result);
  void check_readback(const Axis& axis, const SupplyReadback& r) const;
  [[nodiscard]] double signed_readback(const Axis& axis, const SupplyReadback& r) const;
  void adopt_present_state();
  // The axes, then the auxiliary supply channels: what the start-up and the safe stop go through.
  [[nodiscard]] std::vector<Axis*> supplies();
  [[nodiscard]] AuxiliaryOutcome set_auxiliary_supply(Axis& a, double level_A);
  void settle_one(Axis& a, AuxiliaryOutcome& out);
  void safe_stop(const std::string& reason);  // throws HardwareError listing the failures
  // Runs the safe stop; returns its failure message ("" when everything is off). Never throws.
  std::string safe_stop_noexcept(const std::string& reason) noexcept;
  // Runs f(); on any exception runs the safe stop first, then rethrows — or, when the safe stop failed too,
  // throws a HardwareError that says both (the coils' state must reach the caller, not only stderr).
  template <class F>
  auto guarded(const std::string& reason, F&& f) -> decltype(f());
  void emit(EventKind kind, std::string source, std::string message, bool thrown = false);
  void deliver(const CageEvent& event) noexcept;  // to sink_, swallowing its failures
  [[nodiscard]] double step_interval_s() const;

  CageConfig config_;
  CageLock lock_;  // before the buses: nothing is sent until this process owns every line of the cage
  Clock& clock_;
  EventSink sink_;
  std::mutex sink_mutex_;  // deliver(): the safe stop's lines run on threads of their own
  ModbusBusPool pool_;
  std::vector<std::unique_ptr<ModbusRelayBoard>> boards_;
  std::array<Axis, 3> axes_;
  std::array<SupplyIdentity, 3> identities_;
  std::vector<Axis> auxiliary_;  // the supply channels, in file order (commands_ holds the others)
  std::vector<std::string> auxiliary_names_;
  std::vector<CommandChannel> commands_;
  std::vector<bool> command_maybe_on_;  // until its safe_command succeeded
  // Non-empty: the last safe stop could not switch everything off, and said so (event and exception). Nothing
  // has been energised since, so the destructor does not run the same stop again.
  std::string failed_stop_;
};

}  // namespace hh::cage
