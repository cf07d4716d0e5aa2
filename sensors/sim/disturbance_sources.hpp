// SPDX-License-Identifier: MIT
#pragma once
// The simulated satellite's own magnetic sources, each driven by one disturbance channel's current: a
// magnetorquer rod and a current loop (a harness, a solar-panel string, a heater's return path). Every
// sensor sees their field at its own position, added to the cage's (SimBench::FieldAtPosition).
//
// Torquer rod: a solenoid of N turns on a ferromagnetic core of cross-section A and apparent (effective)
// permeability μ_eff, whose moment in the linear range is N·i·A·μ_eff along its axis (μ_eff, set by the
// core's length-to-diameter ratio through its demagnetising factor, is tens to a few hundred for CubeSat
// rods). The core saturates: m = m_sat·tanh(N·i·A·μ_eff/m_sat), with m_sat = M_s·V of the core. When the
// current returns to zero the core keeps a remanent moment m_r along its axis with the sign of the last
// current that was on (while on, the driving field holds it on its anhysteretic curve). Field: the point
// dipole, B = (μ0/4π)·(3(m·û)û − m)/|u|³ — the rod's length (a few cm) against distances of 5–20 cm makes
// the dipole's error of order (L/2r)², a few %, stated as the model.
//
// Current loop: N turns of radius a carrying i, the field summed by Biot–Savart over 360 straight segments
// (exact for the polygon; 2.5e-5 relative to the circle), linear in i.
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/toml_config.hpp"
#include "sensors/sim/field_source.hpp"

namespace hh::sensors::sim {

enum class DisturbanceKind { torquer_rod, current_loop };

struct DisturbanceSource {
  std::string channel;  // the disturbance channel (its current) driving it
  DisturbanceKind kind = DisturbanceKind::torquer_rod;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // centre, cage (body) frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();       // rod axis or loop normal (normalised on use)
  double turns = 1;
  // Rod: core cross-section (m²), apparent permeability, saturation and remanent moments (A·m²; 0 for none:
  // saturation 0 means a linear core).
  double core_area_m2 = 0;
  double effective_permeability = 1;
  double saturation_moment_Am2 = 0;
  double remanence_moment_Am2 = 0;
  // Loop: radius (m).
  double radius_m = 0;
};

// The moment (A·m²) of a rod at current i with remanence state s (±1 after a positive or negative current,
// 0 never on): linear N·i·A·μ_eff, saturating, and m_r·s while off.
[[nodiscard]] double rod_moment_Am2(const DisturbanceSource& rod, double current_A, double state);
// The small-signal coupling of a rod, dm/di at i = 0 (A·m²/A).
[[nodiscard]] double rod_moment_per_A(const DisturbanceSource& rod);

// The field (µT) of one source at `point_m`, for its current and remanence state.
[[nodiscard]] Eigen::Vector3d source_field_uT(const DisturbanceSource& source, const Eigen::Vector3d& point_m,
                                              double current_A, double state);

// The field per ampere at `point_m` in the linear range (µT/A): the rod's small-signal dipole, or the loop's.
[[nodiscard]] Eigen::Vector3d source_field_per_A_uT(const DisturbanceSource& source, const Eigen::Vector3d& point_m);
// The remanent field at `point_m` after a positive current (µT).
[[nodiscard]] Eigen::Vector3d source_remanence_uT(const DisturbanceSource& source, const Eigen::Vector3d& point_m);

// A channel's current and remanence state over time: the sign of the last current that was on, while off.
class DisturbanceChannelState {
 public:
  explicit DisturbanceChannelState(double zero_tolerance_A = 1e-4) : zero_tolerance_A_(zero_tolerance_A) {}
  void set(double current_A);
  [[nodiscard]] double current_A() const { return current_A_; }
  [[nodiscard]] double state() const { return off() ? last_ : 0.0; }
  [[nodiscard]] bool off() const { return !(current_A_ > zero_tolerance_A_ || current_A_ < -zero_tolerance_A_); }

 private:
  double zero_tolerance_A_;
  double current_A_ = 0;
  double last_ = 0;
};

// The satellite's sources and their channels' states, shared with the chips' field sources: wrap() a
// position → field map (SimBench::FieldAtPosition) so that each chip sees the cage's field plus the sources'
// at its own position; set_current() drives a channel (every source on it). Thread-safe.
class DisturbanceBoard {
 public:
  explicit DisturbanceBoard(std::vector<DisturbanceSource> sources);
  using FieldAtPosition = std::function<FieldSource(const Eigen::Vector3d& position_m)>;
  [[nodiscard]] FieldAtPosition wrap(FieldAtPosition cage_field_at) const;
  // Throws hh::InputError for a channel no source is on.
  void set_current(const std::string& channel, double current_A);
  [[nodiscard]] Eigen::Vector3d field_uT(const Eigen::Vector3d& position_m) const;
  [[nodiscard]] const std::vector<DisturbanceSource>& sources() const { return shared_->sources; }

 private:
  struct Shared {
    std::vector<DisturbanceSource> sources;
    std::vector<DisturbanceChannelState> states;  // one per source
    mutable std::mutex mutex;
  };
  std::shared_ptr<Shared> shared_;
};

// The [disturbance.CHANNEL] tables of a simulation config, in file order: kind ("torquer_rod" |
// "current_loop"), position_m, axis, turns; a rod's core_area_m2, effective_permeability,
// saturation_moment_Am2, remanence_moment_Am2; a loop's radius_m. Unknown keys and bad values are refused with
// file:line (hh::InputError).
[[nodiscard]] std::vector<DisturbanceSource> parse_disturbance_sections(const TomlSection& disturbance);

}  // namespace hh::sensors::sim
