// SPDX-License-Identifier: MIT
#include "cage/cage.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <system_error>
#include <thread>

#include <fmt/format.h>

#include "cage/ramp.hpp"
#include "common/diagnostic_output.hpp"
#include "common/errors.hpp"
#include "common/stop_signal.hpp"

namespace hh::cage {
namespace {
constexpr const char* routine_reason = "de-energise requested";
}  // namespace
namespace {

int sign_of(double v) { return v > 0 ? 1 : v < 0 ? -1 : 0; }

std::string vec_text(const Eigen::Vector3d& v, int digits = 3) {
  return fmt::format("[{:.{}f}, {:.{}f}, {:.{}f}]", v.x(), digits, v.y(), digits, v.z(), digits);
}

}  // namespace

Cage::Cage(CageConfig config, Clock& clock, EventSink sink)
    : config_(std::move(config)),
      lock_(config_),
      clock_(clock),
      sink_(std::move(sink)),
      pool_(config_.bus, clock, [this](const CageEvent& e) {
        if (sink_) deliver(e);
      }) {
  check_slew(config_);  // also for a configuration built in code: every ramp must be able to move
  for (const auto& board : config_.relay_boards)
    boards_.push_back(std::make_unique<ModbusRelayBoard>(board, pool_.bus(board.endpoint)));
  auto connect = [&](Axis& a) {
    a.supply = std::make_unique<ModbusSupply>(*a.config, pool_.bus(a.config->endpoint), clock_);
    if (a.config->relays) {
      const auto board = std::find_if(boards_.begin(), boards_.end(), [&](const auto& b) {
        return b->label() == "relay board " + a.config->relays->board;
      });
      a.relays = std::make_unique<PolarityRelays>(**board, *a.config->relays, a.config->name);
    } else {
      a.sign = 1;
    }
  };
  for (std::size_t i = 0; i < 3; ++i) {
    Axis& a = axes_[i];
    a.config = &config_.axes[i];
    a.label = "axis " + a.config->name;
    a.slew_A_per_s = config_.limits.max_slew_A_per_s;
    connect(a);
  }
  for (const auto& x : config_.auxiliary) {
    if (x.driver == AuxiliaryDriver::command) {
      commands_.emplace_back(x.name, x.command);
      command_maybe_on_.push_back(true);  // unknown until its safe_command ran: the start-up's safe stop runs it
      continue;
    }
    Axis a;
    a.config = &x.supply;
    a.label = "auxiliary channel " + x.name;
    a.slew_A_per_s = x.max_slew_A_per_s;
    connect(a);
    auxiliary_.push_back(std::move(a));
    auxiliary_names_.push_back(x.name);
  }
  // Identify before anything is written: a device that is not what the configuration says is left untouched.
  for (std::size_t i = 0; i < 3; ++i) identities_[i] = axes_[i].supply->identify();
  for (auto& a : auxiliary_) (void)a.supply->identify();
  for (Axis* a : supplies()) {
    a->output_on = true;  // unknown until read: assume the worst
    a->relays_maybe_closed = a->relays != nullptr;
  }
  guarded("start-up failed", [&] {
    adopt_present_state();
    for (Axis* axis : supplies()) {
      Axis& a = *axis;
      // The supply's own protection a little above our limits: it trips if our software ever fails.
      const double ovp = std::min(a.config->max_voltage_V * 1.1 + 0.5, a.config->profile.max_voltage_V * 1.02);
      const double ocp = std::min(a.config->max_current_A * 1.1 + 0.05, a.config->profile.max_current_A * 1.02);
      a.supply->set_protection_limits(ovp, ocp);
      a.supply->set_point(compliance_voltage(*a.config, config_.limits, 0), 0);
      a.voltage_V = compliance_voltage(*a.config, config_.limits, 0);
      a.current_A = 0;
      a.last_write_s = clock_.now_s();
    }
  });
}

Cage::~Cage() {
  // After a safe stop that failed, a second one would only repeat the same attempts (seconds of timeouts on a
  // lost bus) and the same "switch it off by hand": the operator has been told once.
  if (!may_be_energised() || !failed_stop_.empty()) return;
  // Nobody may be listening (a destructor during unwinding): a failure is said on stderr too.
  const std::string failure = safe_stop_noexcept("cage closed");
  if (!failure.empty()) diag::print(stderr, "harness: {}\n", failure);
}

void Cage::emit(EventKind kind, std::string source, std::string message, bool thrown) {
  if (sink_) deliver(CageEvent{clock_.now_s(), kind, std::move(source), std::move(message), thrown});
}

void Cage::deliver(const CageEvent& event) noexcept {
  // Events are information, never control flow: a sink that fails (a closed stderr, a full disk) must not
  // interrupt a ramp or the safe stop half-way. One at a time: the safe stop's lines report from their threads.
  try {
    const std::lock_guard lock(sink_mutex_);
    sink_(event);
  } catch (...) {
  }
}

template <class F>
auto Cage::guarded(const std::string& reason, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const std::exception& e) {
    const std::string stop_failure = safe_stop_noexcept(reason);
    if (!stop_failure.empty()) throw HardwareError(fmt::format("{}; then {}", e.what(), stop_failure));
    throw;
  }
}

bool Cage::may_be_energised() const {
  const auto on = [](const Axis& a) { return a.output_on || a.current_A != 0 || a.relays_maybe_closed; };
  return std::any_of(axes_.begin(), axes_.end(), on) || std::any_of(auxiliary_.begin(), auxiliary_.end(), on) ||
         std::find(command_maybe_on_.begin(), command_maybe_on_.end(), true) != command_maybe_on_.end();
}

std::vector<Cage::Axis*> Cage::supplies() {
  std::vector<Axis*> all;
  for (auto& a : axes_) all.push_back(&a);
  for (auto& a : auxiliary_) all.push_back(&a);
  return all;
}

BusStats Cage::bus_stats() const {
  BusStats total;
  for (const auto& bus : pool_.buses()) {
    const BusStats s = bus->stats();
    total.transactions += s.transactions;
    total.failures += s.failures;
    total.retries += s.retries;
    total.reconnects += s.reconnects;
  }
  return total;
}

double Cage::step_interval_s() const { return ramp_interval_s(config_); }

bool Cage::ramp_axis(Axis& a, double goal_A, bool safe_stop) {
  if (a.current_A == goal_A) return false;
  const RampStep step = ramp_step(a.config->profile, a.slew_A_per_s, step_interval_s(), a.current_A, goal_A);
  const double wait = a.last_write_s + step.min_wait_s - clock_.now_s();
  if (safe_stop) {
    clock_.sleep_through_s(wait);
  } else {
    clock_.sleep_s(wait);
    stop_signal::throw_if_requested();  // the wait ended early: the step is not due yet
  }
  write_current(a, step.next_A);
  return true;
}

void Cage::adopt_present_state() {
  for (Axis* axis : supplies()) {
    Axis& a = *axis;
    const SupplyReadback r = a.supply->read();
    int sign = 1;
    if (a.relays) {
      const PolarityState p = a.relays->read();
      sign = p == PolarityState::negative ? -1 : p == PolarityState::positive ? 1 : 0;
      a.sign = sign;
      a.relays_maybe_closed = p != PolarityState::open;
      if (p == PolarityState::shorted || p == PolarityState::partial)
        emit(EventKind::warning, a.config->name, fmt::format("relays found {} at start", to_string(p)));
    }
    a.output_on = r.output_on;
    a.current_A = r.output_on ? (sign == 0 ? 1 : sign) * std::abs(r.current_set_A) : 0;
    if (a.config->profile.signed_current && r.output_on) a.current_A = r.current_set_A;
    a.voltage_V = r.voltage_set_V;
    if (r.output_on)
      emit(EventKind::warning, a.config->name,
           fmt::format("{} found with its output on ({:.3f} A set, {:.3f} A out) at start: ramping it down",
                       a.supply->label(), r.current_set_A, r.current_out_A));
    if (r.protection != Protection::none)
      emit(EventKind::warning, a.config->name,
           fmt::format("{} shows protection {} at start", a.supply->label(), to_string(r.protection)));
  }
  safe_stop("taking the cage to a known state at start");
}

CurrentPlan Cage::check_field(const Eigen::Vector3d& commanded_field_uT) const {
  return plan_field(config_, commanded_field_uT);
}

FieldResult Cage::apply_field(const Eigen::Vector3d& commanded_field_uT) {
  return guarded("set point refused or failed", [&] { return apply(plan_field(config_, commanded_field_uT)); });
}

FieldResult Cage::apply_currents(const Eigen::Vector3d& currents_A) {
  return guarded("set point refused or failed", [&] { return apply(plan_currents(config_, currents_A)); });
}

FieldResult Cage::apply(const CurrentPlan& plan) {
  stop_signal::throw_if_requested();
  FieldResult result;
  result.started_s = clock_.now_s();
  result.commanded_field_uT = plan.commanded_field_uT;
  result.predicted_field_uT = plan.predicted_field_uT;
  result.currents_A = plan.quantised_currents_A;
  const std::uint64_t retries_before = bus_stats().retries;

  const Eigen::Vector3d target = plan.quantised_currents_A;
  Eigen::Vector3d first_leg = target;
  std::array<int, 3> new_sign{};
  for (std::size_t i = 0; i < 3; ++i) {
    const Axis& a = axes_[i];
    if (!a.relays) continue;
    const int want = sign_of(target(static_cast<int>(i)));
    if (want != 0 && want != a.sign) {
      new_sign[i] = want;
      first_leg(static_cast<int>(i)) = 0;  // down to zero on the old polarity first
    }
  }
  ramp_to(first_leg);
  for (std::size_t i = 0; i < 3; ++i)
    if (new_sign[i] != 0) {
      switch_polarity(axes_[i], new_sign[i]);
      ++result.polarity_switches;
    }
  ramp_to(target);
  result.commanded_s = clock_.now_s();
  settle(plan, result);
  result.bus_retries = bus_stats().retries - retries_before;
  return result;
}

void Cage::write_current(Axis& a, double current_A) {
  if (current_A != 0) failed_stop_.clear();  // energised again: a later stop must run
  const double v = compliance_voltage(*a.config, config_.limits, current_A);
  a.supply->set_point(v, a.config->profile.signed_current ? current_A : std::abs(current_A));
  a.current_A = current_A;
  a.voltage_V = v;
  a.last_write_s = clock_.now_s();
}

void Cage::ramp_to(const Eigen::Vector3d& target_A) {
  for (auto& a : axes_) {
    if (target_A(a.config->index) == 0 || a.output_on) continue;
    write_current(a, 0);  // output on at zero current, then ramp
    a.supply->set_output(true);
    a.output_on = true;
  }
  for (;;) {
    stop_signal::throw_if_requested();
    bool moved = false;
    for (auto& a : axes_) moved = ramp_axis(a, target_A(a.config->index), false) || moved;
    if (!moved) break;
  }
}

void Cage::switch_polarity(Axis& a, int sign) {
  const int old_sign = a.sign;
  if (a.output_on && a.sign != 0) {
    const std::string still = wait_for_zero_current(a);
    if (!still.empty()) throw HardwareError(still);
  }
  if (a.output_on) {
    a.supply->set_output(false);
    a.output_on = false;
  }
  clock_.sleep_s(a.config->decay_wait_s());
  // Verify that the coil has let go before a relay moves: switching an inductor under current arcs.
  const double deadline = clock_.now_s() + config_.limits.settle_timeout_s;
  for (;;) {
    stop_signal::throw_if_requested();
    const SupplyReadback r = a.supply->read();
    if (r.protection != Protection::none)
      throw HardwareError(fmt::format("{} tripped ({}) during the polarity switch of {}", a.supply->label(),
                                      to_string(r.protection), a.label));
    if (std::abs(r.current_out_A) <= config_.limits.settle_tolerance_A) break;
    if (clock_.now_s() > deadline)
      throw HardwareError(
          fmt::format("{}: the current did not decay before the polarity switch ({:.4f} A read "
                      "back {:.1f} s after output off)",
                      a.label, r.current_out_A, config_.limits.settle_timeout_s));
    clock_.sleep_s(step_interval_s());
  }
  a.relays_maybe_closed = true;
  a.sign = 0;
  a.relays->close_pair(sign);  // opens all four, reads them back, then closes the new pair and reads it back
  a.sign = sign;
  emit(EventKind::info, a.config->name,
       fmt::format("polarity {} -> {}",
                   old_sign > 0   ? "+"
                   : old_sign < 0 ? "-"
                                  : "open",
                   sign > 0 ? "+" : "-"));
}

double Cage::signed_readback(const Axis& a, const SupplyReadback& r) const {
  if (a.config->profile.signed_current) return r.current_out_A;
  return (a.sign == 0 ? 1 : a.sign) * r.current_out_A + 0.0;  // + 0.0: no "-0.0000 A" in messages
}

void Cage::check_readback(const Axis& a, const SupplyReadback& r) const {
  if (r.protection != Protection::none)
    throw HardwareError(fmt::format("{} tripped: {} (protection register {}); output {}", a.supply->label(),
                                    to_string(r.protection), r.protection_raw, r.output_on ? "on" : "off"));
  if (a.output_on && !r.output_on)
    throw HardwareError(fmt::format(
        "{} switched its output off by itself (front panel, or a protection without flag)", a.supply->label()));
  if (r.current_set_raw != a.supply->current_set_raw_written() ||
      r.voltage_set_raw != a.supply->voltage_set_raw_written())
    throw HardwareError(
        fmt::format("{}: set points read back as {} / {} counts (V / I) but {} / {} were written "
                    "(changed at the front panel, or a write was lost)",
                    a.supply->label(), r.voltage_set_raw, r.current_set_raw, a.supply->voltage_set_raw_written(),
                    a.supply->current_set_raw_written()));
}

void Cage::settle(const CurrentPlan& plan, FieldResult& result) {
  const auto& limits = config_.limits;
  const double poll = step_interval_s();
  for (int attempt = 0;; ++attempt) {
    const double start = clock_.now_s();
    std::array<std::optional<double>, 3> within_since;
    std::array<SupplyReadback, 3> last{};
    for (;;) {
      stop_signal::throw_if_requested();
      const double round_start = clock_.now_s();
      for (std::size_t i = 0; i < 3; ++i) {
        Axis& a = axes_[i];
        last[i] = a.supply->read();
        check_readback(a, last[i]);
        const double err = std::abs(signed_readback(a, last[i]) - a.current_A);
        if (err <= limits.settle_tolerance_A) {
          if (!within_since[i]) within_since[i] = last[i].time_s;
        } else {
          within_since[i].reset();
        }
      }
      const bool all =
          std::all_of(within_since.begin(), within_since.end(), [](const auto& t) { return t.has_value(); });
      if (all) {
        const double since = std::max({*within_since[0], *within_since[1], *within_since[2]});
        if (clock_.now_s() - since >= limits.settle_hold_s) {
          result.settled_s = clock_.now_s();
          result.settle_time_s = since - result.commanded_s;
          for (std::size_t i = 0; i < 3; ++i) {
            const Axis& a = axes_[i];
            AxisOutcome& o = result.axes[i];
            o.axis = a.config->name;
            o.current_commanded_A = a.current_A;
            o.voltage_commanded_V = a.voltage_V;
            o.current_readback_A = signed_readback(a, last[i]);
            o.polarity_sign = a.sign;
            o.readback = last[i];
            result.readback_currents_A(static_cast<int>(i)) = o.current_readback_A;
          }
          return;
        }
      }
      if (clock_.now_s() - start > limits.settle_timeout_s) break;
      const double elapsed = clock_.now_s() - round_start;
      if (elapsed < poll) clock_.sleep_s(poll - elapsed);
    }
    // Timed out: say exactly which axis is off and what the supply reports.
    std::vector<std::string> why;
    for (std::size_t i = 0; i < 3; ++i) {
      if (within_since[i]) continue;
      const Axis& a = axes_[i];
      const SupplyReadback& r = last[i];
      std::string hint;
      if (r.regulation == Regulation::cv && a.current_A != 0)
        hint = fmt::format(
            " — reads CV at {:.2f} V: coil resistance above the configured {} Ω, an open circuit, or a "
            "frozen read-back?",
            r.voltage_set_V, a.config->coil_resistance_ohm);
      why.push_back(fmt::format("axis {} reads back {:+.4f} A for {:+.4f} A set{}", a.config->name,
                                signed_readback(a, r), a.current_A, hint));
    }
    const std::string message =
        fmt::format("set point {} µT did not settle within {} s (tolerance {} A, hold {} s): {}",
                    vec_text(plan.commanded_field_uT), limits.settle_timeout_s, limits.settle_tolerance_A,
                    limits.settle_hold_s, fmt::join(why, "; "));
    emit(EventKind::timeout, "cage", message);
    if (limits.on_settle_timeout == OnSettleTimeout::abort || attempt >= limits.settle_retries)
      throw HardwareError(message);
    ++result.settle_retries;
    emit(EventKind::retry, "cage",
         fmt::format("re-writing the set points (settle retry {}/{})", attempt + 1, limits.settle_retries));
    for (auto& a : axes_) write_current(a, a.current_A);
  }
}

void Cage::hold(double duration_s, double poll_interval_s) {
  guarded("hold interrupted", [&] {
    const double end = clock_.now_s() + duration_s;
    double next_poll = clock_.now_s();
    // A read-back that does not move at all (V and I out identical, noise included) for this many polls is
    // suspect: a supply whose measuring loop hung keeps answering with its last values, and a trip or an open
    // coil would then go unnoticed. Said once per axis per hold; a very quiet supply may trigger it too.
    constexpr int frozen_polls = 20;
    std::array<std::optional<SupplyReadback>, 3> previous;
    std::array<int, 3> unchanged{};
    while (clock_.now_s() < end) {
      stop_signal::throw_if_requested();
      if (clock_.now_s() >= next_poll) {
        for (std::size_t i = 0; i < 3; ++i) {
          Axis& a = axes_[i];
          const SupplyReadback r = a.supply->read();
          check_readback(a, r);
          const bool same = previous[i] && previous[i]->current_out_A == r.current_out_A &&
                            previous[i]->voltage_out_V == r.voltage_out_V;
          unchanged[i] = same ? unchanged[i] + 1 : 0;
          previous[i] = r;
          if (unchanged[i] == frozen_polls && a.current_A != 0)
            emit(EventKind::warning, a.config->name,
                 fmt::format("{}: read-back frozen? {:.4f} A / {:.3f} V out, unchanged over {} polls ({:.0f} s)",
                             a.supply->label(), r.current_out_A, r.voltage_out_V, frozen_polls + 1,
                             frozen_polls * poll_interval_s));
        }
        // An auxiliary supply that trips or switches off while held fails the hold like a coil's supply: the
        // safe stop then ends every channel and coil, and the set point is not recorded as if it had held.
        for (Axis& a : auxiliary_)
          if (a.output_on) check_readback(a, a.supply->read());
        next_poll = clock_.now_s() + poll_interval_s;
      }
      clock_.sleep_s(std::min(end, next_poll) - clock_.now_s());  // a stop request ends the wait
    }
  });
}

std::array<SupplyReadback, 3> Cage::read_back() {
  return guarded("read-back failed", [&] {
    std::array<SupplyReadback, 3> out;
    for (std::size_t i = 0; i < 3; ++i) out[i] = axes_[i].supply->read();
    return out;
  });
}

void Cage::de_energise() { safe_stop(routine_reason); }

void Cage::de_energise(const std::string& why) { safe_stop(why); }

void Cage::safe_stop(const std::string& reason) {
  const std::vector<Axis*> all = supplies();  // the axes, then the auxiliary supply channels
  const std::size_t n = all.size();
  std::vector<std::string> axis_failure(n);  // empty: fine
  std::vector<std::string> readback_failure(n);
  std::vector<char> off(n, 0);
  std::vector<std::string> relay_failures;
  // After the first transaction on a line that got no reply at all, every other one on that line gets one
  // attempt: a silent RS-485 line (or a lost gateway) costs one response timeout per device, not its retries.
  pool_.set_one_try_when_silent(true);
  std::vector<std::shared_ptr<ModbusBus>> supply_bus(n);  // looked up here: the pool is not shared by threads
  for (std::size_t i = 0; i < n; ++i) supply_bus[i] = pool_.bus(all[i]->config->endpoint);
  // A unit that stays silent must not hold up the others: one attempt per transaction for it once it failed.
  auto give_up_on = [&](std::size_t i, const std::exception& e) {
    axis_failure[i] = e.what();
    supply_bus[i]->set_unit_retries(all[i]->config->endpoint.unit, 0);
  };

  // Steps 1 to 3 for the axes of one line (or of all lines, taken in turn).
  auto stop_axes = [&](const std::vector<std::size_t>& members) noexcept {
    // 1. Ramp every axis to zero within the slew limit, all together. Its waits last their full time even after
    // a stop request: this is what the stop request asked for.
    for (;;) {
      bool moved = false;
      for (const std::size_t i : members) {
        if (!axis_failure[i].empty()) continue;
        try {
          moved = ramp_axis(*all[i], 0.0, true) || moved;
        } catch (const std::exception& e) {
          give_up_on(i, e);
        }
      }
      if (!moved) break;
    }
    // 2. The coil current follows the set point with its L/R lag, and the decay wait below is the
    // configuration's estimate: read back (output still on, so the supply measures it) that it has reached
    // zero.
    for (const std::size_t i : members)
      if (axis_failure[i].empty() && all[i]->output_on) readback_failure[i] = wait_for_zero_current(*all[i]);
    // 3. Outputs off (also for an axis whose ramp failed: it may still accept this).
    for (const std::size_t i : members) {
      Axis& a = *all[i];
      if (!a.output_on && a.current_A == 0) {
        off[i] = 1;
        continue;
      }
      try {
        a.supply->set_output(false);
        a.output_on = false;
        a.current_A = 0;
        off[i] = 1;
      } catch (const std::exception& e) {
        if (axis_failure[i].empty()) give_up_on(i, e);
      }
    }
  };
  // In real time the axes of different lines go down in parallel, each line on its own thread, so that a silent
  // line's timeouts do not keep a healthy axis energised. In virtual time a timeout costs no simulated time, and
  // the stop stays one thread (its events in a fixed order).
  std::vector<std::vector<std::size_t>> lines;
  for (std::size_t i = 0; i < n; ++i) {
    auto same = std::find_if(lines.begin(), lines.end(),
                             [&](const auto& line) { return supply_bus[line.front()] == supply_bus[i]; });
    if (same == lines.end())
      lines.push_back({i});
    else
      same->push_back(i);
  }
  if (lines.size() > 1 && !clock_.is_virtual()) {
    std::vector<std::thread> threads;
    std::size_t started = 0;
    try {
      for (; started < lines.size(); ++started) threads.emplace_back(stop_axes, std::cref(lines[started]));
    } catch (const std::system_error&) {
      // No thread to be had: the rest on this one.
    }
    for (std::size_t l = started; l < lines.size(); ++l) stop_axes(lines[l]);
    for (auto& t : threads) t.join();
  } else {
    std::vector<std::size_t> every(n);
    for (std::size_t i = 0; i < n; ++i) every[i] = i;
    stop_axes(every);
  }
  std::vector<std::string> readback_failures;
  for (auto& still : readback_failure)
    if (!still.empty()) readback_failures.push_back(std::move(still));
  double decay = 0;
  for (const Axis* a : all) decay = std::max(decay, a->config->decay_wait_s());
  // 4. Relays open once the coils let go. Also for an axis whose supply is lost: breaking its current at the
  // relays (they may arc) is better than leaving the coil energised.
  const bool any_relays = std::any_of(all.begin(), all.end(), [](const Axis* a) { return a->relays_maybe_closed; });
  if (any_relays) clock_.sleep_through_s(decay);
  for (std::size_t i = 0; i < n; ++i) {
    Axis& a = *all[i];
    if (!a.relays || !a.relays_maybe_closed) continue;
    try {
      a.relays->open_all();
      a.relays_maybe_closed = false;
      a.sign = 0;
    } catch (const std::exception& e) {
      relay_failures.push_back(fmt::format("{} relays: {}", a.label, e.what()));
      const auto& board = config_.relay_board(a.config->relays->board);
      pool_.bus(board.endpoint)->set_unit_retries(board.endpoint.unit, 0);  // the next axis's relays: one try
    }
  }
  for (const auto& bus : pool_.buses()) bus->set_all_retries(-1);
  pool_.set_one_try_when_silent(false);

  // 5. The channels the ground-support equipment drives: their safe_command (each has its own deadline).
  std::vector<std::string> command_failures;
  for (std::size_t k = 0; k < commands_.size(); ++k) {
    if (!command_maybe_on_[k]) continue;
    try {
      const ShellResult r = commands_[k].make_safe();
      if (r.ok())
        command_maybe_on_[k] = false;
      else
        command_failures.push_back(
            fmt::format("auxiliary channel {}: safe_command failed ({}) — switch it off by hand", commands_[k].name(),
                        r.describe(commands_[k].config().timeout_s)));
    } catch (const std::exception& e) {
      command_failures.push_back(fmt::format("auxiliary channel {}: safe_command: {} — switch it off by hand",
                                             commands_[k].name(), e.what()));
    }
  }

  std::vector<std::string> failures;
  for (std::size_t i = 0; i < n; ++i) {
    if (axis_failure[i].empty()) continue;
    const Axis& a = *all[i];
    if (off[i] != 0)
      failures.push_back(fmt::format("{}: {} (its output-off command was then accepted)", a.label, axis_failure[i]));
    else if (a.relays && !a.relays_maybe_closed)
      failures.push_back(
          fmt::format("{}: {} — {} could not be switched off; its relays are open, so the coil "
                      "carries no current, but switch the supply off by hand",
                      a.label, axis_failure[i], a.supply->label()));
    else
      failures.push_back(
          fmt::format("{}: {} — COULD NOT SWITCH IT OFF: the coil of {} may still carry "
                      "current; switch {} off by hand",
                      a.label, axis_failure[i], a.label, a.supply->label()));
  }
  failures.insert(failures.end(), readback_failures.begin(), readback_failures.end());
  failures.insert(failures.end(), relay_failures.begin(), relay_failures.end());
  failures.insert(failures.end(), command_failures.begin(), command_failures.end());
  if (failures.empty()) {
    failed_stop_.clear();
    // A requested de-energise (every ambient check of a campaign does one) is routine, not a safe stop.
    emit(EventKind::info, "cage",
         reason == routine_reason ? std::string("coils off as requested: outputs off, relays open")
                                  : fmt::format("safe stop ({}): outputs off, relays open", reason));
    return;
  }
  const std::string message = fmt::format("safe stop ({}) incomplete: {}", reason, fmt::join(failures, "; "));
  failed_stop_ = message;
  emit(EventKind::fault, "cage", message, /*thrown=*/true);
  throw HardwareError(message);
}

AuxiliaryOutcome Cage::set_auxiliary(std::string_view channel, double level_A) {
  const AuxiliaryConfig& x = config_.auxiliary_channel(channel);
  const std::string& where =
      x.driver == AuxiliaryDriver::command ? x.command.where_max_current : x.supply.where_max_current;
  if (!std::isfinite(level_A) || std::abs(level_A) > x.max_current_A())
    throw InputError(fmt::format("auxiliary channel {}: {} A is beyond its max_current_A = {} A ({})", x.name,
                                 level_A, x.max_current_A(), where));
  return guarded("auxiliary channel set point refused or failed", [&] {
    stop_signal::throw_if_requested();
    if (x.driver == AuxiliaryDriver::command) {
      std::size_t k = 0;
      while (commands_[k].name() != x.name) ++k;
      command_maybe_on_[k] = true;  // from the first byte: a failure leaves it for the safe stop's safe_command
      AuxiliaryOutcome out;
      out.channel = x.name;
      out.readback_A = commands_[k].set_level(level_A);
      out.level_set_A = level_A;
      out.settled_s = clock_.now_s();
      emit(EventKind::info, x.name, fmt::format("auxiliary channel {}: {:+.6f} A by its command", x.name, level_A));
      return out;
    }
    std::size_t k = 0;
    while (auxiliary_names_[k] != x.name) ++k;
    return set_auxiliary_supply(auxiliary_[k], level_A);
  });
}

AuxiliaryOutcome Cage::set_auxiliary_supply(Axis& a, double level_A) {
  AuxiliaryOutcome out;
  out.channel = a.config->name;
  const double step = a.config->profile.current_step_A();
  const double target = std::round(level_A / step) * step + 0.0;  // + 0.0: never -0
  const auto ramp_to_level = [&](double goal_A) {
    for (;;) {
      stop_signal::throw_if_requested();
      if (!ramp_axis(a, goal_A, false)) break;
    }
  };
  if (target == 0) {  // off: ramped down, the current seen at zero, output off (the relays stay as they are)
    ramp_to_level(0);
    if (a.output_on) {
      const std::string still = wait_for_zero_current(a);
      if (!still.empty()) throw HardwareError(still);
      a.supply->set_output(false);
      a.output_on = false;
    }
    out.readback_A = 0.0;
    out.settled_s = clock_.now_s();
    return out;
  }
  const int want = sign_of(target);
  if (a.relays && want != a.sign) {
    ramp_to_level(0);
    switch_polarity(a, want);
  }
  if (!a.output_on) {
    write_current(a, 0);  // output on at zero current, then ramp
    a.supply->set_output(true);
    a.output_on = true;
  }
  ramp_to_level(target);
  settle_one(a, out);
  return out;
}

void Cage::settle_one(Axis& a, AuxiliaryOutcome& out) {
  const auto& limits = config_.limits;
  const double start = clock_.now_s();
  std::optional<double> within_since;
  SupplyReadback r;
  for (;;) {
    stop_signal::throw_if_requested();
    r = a.supply->read();
    check_readback(a, r);
    if (std::abs(signed_readback(a, r) - a.current_A) <= limits.settle_tolerance_A) {
      if (!within_since) within_since = r.time_s;
      if (clock_.now_s() - *within_since >= limits.settle_hold_s) break;
    } else {
      within_since.reset();
    }
    if (clock_.now_s() - start > limits.settle_timeout_s)
      throw HardwareError(fmt::format("{}: reads back {:+.4f} A for {:+.4f} A set, not within {} A after {} s",
                                      a.label, signed_readback(a, r), a.current_A, limits.settle_tolerance_A,
                                      limits.settle_timeout_s));
    clock_.sleep_s(step_interval_s());
  }
  out.level_set_A = a.current_A;
  out.readback_A = signed_readback(a, r);
  out.settled_s = clock_.now_s();
}

std::string Cage::wait_for_zero_current(const Axis& a) {
  const double deadline = clock_.now_s() + config_.limits.settle_timeout_s;
  double current = 0;
  try {
    for (;;) {
      current = a.supply->read().current_out_A;
      if (std::abs(current) <= config_.limits.settle_tolerance_A) return {};
      if (clock_.now_s() > deadline) break;
      clock_.sleep_through_s(step_interval_s());
    }
  } catch (const std::exception&) {
    return {};  // a supply that cannot be read now: it is switched off and its relays opened all the same
  }
  const std::string message = fmt::format(
      "{}: {} still reads back {:.4f} A {} s after its set point reached zero (a frozen read-back, or a "
      "supply that does not follow its set point); output switched off and relays opened all the same",
      a.label, a.supply->label(), current, config_.limits.settle_timeout_s);
  emit(EventKind::fault, a.config->name, message);
  return message;
}

std::string Cage::safe_stop_noexcept(const std::string& reason) noexcept {
  try {
    safe_stop(reason);
    return {};
  } catch (const std::exception& e) {
    return e.what();
  } catch (...) {
    return "safe stop failed with an unknown error";
  }
}

}  // namespace hh::cage
