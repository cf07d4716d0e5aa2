// SPDX-License-Identifier: MIT
#include "cage/force_off.hpp"

#include <cmath>

#include <fmt/format.h>

#include "cage/cage_lock.hpp"
#include "cage/command_channel.hpp"
#include "cage/modbus_bus.hpp"
#include "cage/modbus_supply.hpp"
#include "cage/ramp.hpp"
#include "cage/relay_board.hpp"

namespace hh::cage {
namespace {

void emit(const EventSink& sink, Clock& clock, EventKind kind, const std::string& source, std::string message) {
  if (!sink) return;
  try {
    sink({clock.now_s(), kind, source, std::move(message)});
  } catch (...) {
    // An event that cannot be printed must not keep a supply on.
  }
}

// The axis as the supply really is: the configured profile unless the model register names another model of
// the same family, whose scales are then the ones that turn registers into amps. A read failure here is left to
// the status read that follows, which reports it.
AxisConfig as_detected(const AxisConfig& axis, const std::string& device, ModbusBus& bus, Clock& clock,
                       const EventSink& sink, std::string& note) {
  AxisConfig used = axis;
  if (!axis.profile.id_register) return used;
  int code = -1;
  try {
    code = bus.read_registers(axis.endpoint.unit, 3, *axis.profile.id_register, 1, device)[0];
  } catch (const std::exception&) {
    return used;
  }
  const SupplyProfile* detected = detect_builtin_profile(axis.profile, code);
  if (!detected) {
    note = fmt::format("model register reads {}, which no profile knows: the configured {} scale used; ",
                       describe_model_code(axis.profile, code), axis.profile.name);
    emit(sink, clock, EventKind::warning, axis.name, device + ": " + note.substr(0, note.size() - 2));
    return used;
  }
  if (detected->name == axis.profile.name) return used;
  note = fmt::format("the supply is a {}, not the {} of {}: its scale used (fix the profile); ",
                     describe_model_code(axis.profile, code), axis.profile.name, axis.where_profile);
  emit(sink, clock, EventKind::warning, axis.name, device + ": " + note.substr(0, note.size() - 2));
  used.profile = *detected;
  return used;
}

ForceOffItem command_off(const AuxiliaryConfig& x) {
  ForceOffItem item{"auxiliary " + x.name, false, {}};
  try {
    const ShellResult r = CommandChannel(x.name, x.command).make_safe();
    item.ok = r.ok();
    item.detail = r.ok() ? "safe_command ran" : "safe_command failed: " + r.describe(x.command.timeout_s);
  } catch (const std::exception& e) {
    item.detail = e.what();
  }
  return item;
}

// `device` names it ("supply x", "auxiliary mtq_x"); `slew_A_per_s` is its limit.
ForceOffItem supply_off(const AxisConfig& axis, const std::string& device, double slew_A_per_s, ModbusBusPool& pool,
                        Clock& clock, const EventSink& sink, double interval) {
  ForceOffItem item{device, false, {}};
  std::shared_ptr<ModbusBus> bus;
  try {
    bus = pool.bus(axis.endpoint);
  } catch (const std::exception& e) {
    item.detail = e.what();
    return item;
  }
  std::string note;
  const AxisConfig used = as_detected(axis, device, *bus, clock, sink, note);
  ModbusSupply supply(used, bus, clock);
  SupplyReadback r;
  try {
    r = supply.read();
  } catch (const std::exception& e) {
    // Without a read-back there is no ramp to do, but "output off" is harmless whatever the supply's state:
    // send it before reporting, in case only the read is failing.
    std::string blind;
    try {
      supply.set_output(false);
      blind = "output-off sent blind and acknowledged";
    } catch (const std::exception& e2) {
      blind = "output-off sent blind, not acknowledged either";
    }
    item.detail = fmt::format("{}{}; {}", note, e.what(), blind);
    return item;
  }
  try {
    if (r.output_on) {
      // From whatever it is set to (a bipolar supply keeps its sign), the Cage's ramp step, whole waits: with the
      // detected scale every step stays within the slew limit whatever the file said.
      double current = r.current_set_A;
      while (current != 0) {
        const RampStep step = ramp_step(used.profile, slew_A_per_s, interval, current, 0.0);
        clock.sleep_through_s(step.min_wait_s);
        supply.set_point(r.voltage_set_V, step.next_A);
        current = step.next_A;
      }
    }
    supply.set_output(false);
    item.ok = true;
    item.detail = note + (r.output_on ? fmt::format("was on at {:.3f} A / {:.2f} V: ramped down, output off",
                                                    r.current_out_A, r.voltage_out_V)
                                      : std::string("output off"));
  } catch (const std::exception& e) {
    std::string blind;
    try {
      supply.set_output(false);
      blind = "; output-off sent and acknowledged";
    } catch (const std::exception&) {
      blind = "; output-off not acknowledged";
    }
    item.detail = note + e.what() + blind;
  }
  return item;
}

}  // namespace

std::vector<ForceOffItem> force_off(const CageConfig& config, Clock& clock, const EventSink& sink,
                                    ForceOffLock lock) {
  check_slew(config);
  CageLock owned;
  try {
    owned = CageLock(config);
  } catch (const CageBusy& e) {
    if (lock == ForceOffLock::take) throw;
    emit(sink, clock, EventKind::warning, "cage",
         fmt::format("{} is held by PID {} (lock {}): switching it off all the same (--force); that process "
                     "will stop with a fault",
                     e.holder.line, e.holder.pid, e.holder.file.string()));
  }
  ModbusBusPool pool(config.bus, clock, sink);
  std::vector<ForceOffItem> items;
  const double interval = ramp_interval_s(config);
  double decay = 0;
  for (const auto& axis : config.axes) {
    decay = std::max(decay, axis.decay_wait_s());
    items.push_back(
        supply_off(axis, "supply " + axis.name, config.limits.max_slew_A_per_s, pool, clock, sink, interval));
  }
  // The satellite's own loads driven for the disturbance campaign: the same ramp down and output off.
  // A channel the ground-support equipment drives gets its safe_command.
  for (const auto& x : config.auxiliary) {
    if (x.driver == AuxiliaryDriver::command) {
      items.push_back(command_off(x));
      continue;
    }
    decay = std::max(decay, x.supply.decay_wait_s());
    items.push_back(supply_off(x.supply, "auxiliary " + x.name, x.max_slew_A_per_s, pool, clock, sink,
                               std::max(interval, x.supply.min_query_interval_s)));
  }
  clock.sleep_through_s(decay);
  for (const auto& board_config : config.relay_boards) {
    ForceOffItem item{"relay board " + board_config.name, false, {}};
    try {
      ModbusRelayBoard board(board_config, pool.bus(board_config.endpoint));
      std::vector<int> opened;
      std::vector<const AxisConfig*> relayed;
      for (const auto& axis : config.axes) relayed.push_back(&axis);
      for (const auto& x : config.auxiliary)
        if (x.driver == AuxiliaryDriver::modbus_supply) relayed.push_back(&x.supply);
      for (const AxisConfig* a : relayed) {
        const AxisConfig& axis = *a;
        if (!axis.relays || axis.relays->board != board_config.name) continue;
        PolarityRelays relays(board, *axis.relays, axis.name);
        relays.open_all();
        opened.insert(opened.end(), {axis.relays->positive[0], axis.relays->positive[1], axis.relays->negative[0],
                                     axis.relays->negative[1]});
      }
      item.ok = true;
      item.detail = fmt::format("relays {} open (read back)", fmt::join(opened, ", "));
    } catch (const std::exception& e) {
      item.detail = e.what();
    }
    items.push_back(std::move(item));
  }
  return items;
}

}  // namespace hh::cage
