// SPDX-License-Identifier: MIT
#include "cage/sim/simulated_cage.hpp"

#include <cstdlib>

#include <fmt/format.h>
#include <modbus/modbus.h>
#include <unistd.h>

#include "common/echo.hpp"
#include "common/errors.hpp"
#include "vocabulary/axis.hpp"

namespace hh::cage::sim {

int SimulatedCage::unit_of(const std::string& target) const {
  if (target.rfind("auxiliary.", 0) == 0) {
    const std::string name = target.substr(10);
    for (std::size_t k = 0; k < auxiliary_names_.size(); ++k)
      if (auxiliary_names_[k] == name) return unit_first_auxiliary + static_cast<int>(k);
    throw InputError(
        fmt::format("fault target {}: the cage file has no [auxiliary.NAME] of that name", echo(target)));
  }
  const std::optional<Axis> axis = parse_axis(target);  // else the relay board
  return axis ? unit_x + index_of(*axis) : unit_relay_board;
}

int SimulatedCage::supply_of_unit(int unit) {
  return unit >= unit_first_auxiliary ? first_auxiliary_supply + (unit - unit_first_auxiliary) : unit - unit_x;
}

SimulatedCage::SimulatedCage(const CageConfig& cage, const SimParameters& params, Clock& clock, ServeOptions serve,
                             const std::vector<FaultSpec>& faults)
    : params_(params), clock_(clock), physics_(cage, params, clock.now_s()) {
  if (cage.relay_boards.size() > 1)
    throw InputError(fmt::format("{}: the simulated cage serves one relay board (unit {}), the configuration has {}",
                                 cage.relay_boards[1].where, unit_relay_board, cage.relay_boards.size()));
  for (std::size_t i = 0; i < 3; ++i)
    units_[static_cast<int>(i) + 1] =
        std::make_unique<SupplyModel>(cage.axes[i].profile, static_cast<int>(i), physics_,
                                      params.readback_noise_counts, params.seed * 7919 + i + 1, clock.now_s());
  // The auxiliary supplies, on the gateway's units 20, 21, ... in file order: the same supply model as the coils'.
  int supply = first_auxiliary_supply;
  for (std::size_t k = 0; k < cage.auxiliary.size(); ++k) {
    const AuxiliaryConfig& x = cage.auxiliary[k];
    if (x.driver == AuxiliaryDriver::command)
      throw InputError(
          fmt::format("{}: auxiliary channel {} is driven by a command, which a simulation would run "
                      "for real: simulate it as a supply on the cage's bus (connection, profile, ...)",
                      x.where, x.name));
    units_[unit_first_auxiliary + static_cast<int>(k)] =
        std::make_unique<SupplyModel>(x.supply.profile, supply, physics_, params.readback_noise_counts,
                                      params.seed * 7919 + 101 + k, clock.now_s());
    ++supply;
    auxiliary_names_.push_back(x.name);
  }
  if (!cage.relay_boards.empty())
    units_[unit_relay_board] = std::make_unique<RelayBoardModel>(cage.relay_boards[0].relay_count, physics_);
  for (const auto& f : faults) add_fault(f);

  ServerOptions options;
  options.tcp = serve.tcp;
  options.tcp_host = serve.tcp_host;
  options.tcp_port = serve.tcp_port;
  options.loopback_only = serve.loopback_only;
  options.rtu = serve.rtu;
  if (serve.rtu) {
    if (serve.rtu_link.empty()) {
      char pattern[] = "/tmp/hh-cage-sim-XXXXXX";
      if (!mkdtemp(pattern)) throw std::runtime_error("simulated cage: cannot create a temporary directory");
      temp_dir_ = pattern;
      serve.rtu_link = temp_dir_ / "ttyCAGE";
    }
    options.rtu_link = serve.rtu_link.string();
    for (const auto& [unit, model] : units_) options.rtu_units.insert(unit);
  }
  server_ =
      std::make_unique<ModbusSimServer>(options, [this](modbus_t* ctx, const Request& r) { return handle(ctx, r); });
}

SimulatedCage::~SimulatedCage() {
  server_.reset();  // stops the thread before the units go
  if (!temp_dir_.empty()) {
    std::error_code ec;
    std::filesystem::remove_all(temp_dir_, ec);
  }
}

CageConfig SimulatedCage::client_config(const CageConfig& cage, bool rtu) const {
  CageConfig c = cage;
  ModbusEndpoint e;
  if (rtu) {
    e.transport = ModbusEndpoint::Transport::rtu;
    e.device = rtu_link();
  } else {
    e.transport = ModbusEndpoint::Transport::tcp;
    e.host = "127.0.0.1";
    e.port = std::to_string(tcp_port());
  }
  for (std::size_t i = 0; i < 3; ++i) c.axes[i].endpoint = e.with_unit(static_cast<int>(i) + 1);
  for (auto& b : c.relay_boards) b.endpoint = e.with_unit(unit_relay_board);
  // Auxiliary supplies point here too, at the units that serve them: nothing built from a simulation's
  // configuration reaches the lab's devices.
  for (std::size_t k = 0; k < c.auxiliary.size(); ++k)
    c.auxiliary[k].supply.endpoint = e.with_unit(unit_first_auxiliary + static_cast<int>(k));
  return c;
}

SimStats SimulatedCage::stats() const {
  std::lock_guard lock(mutex_);
  SimStats s = stats_;
  s.physics = physics_.stats();
  return s;
}

void SimulatedCage::add_fault(const FaultSpec& fault) {
  std::lock_guard lock(mutex_);
  faults_.push_back({fault, unit_of(fault.target), 0, false});
}

ReplyPlan SimulatedCage::handle(modbus_t* ctx, const Request& r) {
  ReplyPlan plan;
  const int unit = r.unit();
  const auto found = units_.find(unit);
  if (found == units_.end()) {
    // A gateway answers for a device it cannot reach; an RTU line stays silent.
    if (!r.rtu)
      modbus_reply_exception(ctx, r.bytes, MODBUS_EXCEPTION_GATEWAY_TARGET);
    else
      plan.send = false;
    return plan;
  }
  UnitModel& model = *found->second;
  if (model.vanished()) {
    plan.send = false;
    return plan;
  }
  const double t = clock_.now_s();
  bool frozen = false;
  {
    std::lock_guard lock(mutex_);
    UnitStats& us = stats_.units[unit];
    const std::uint64_t index = ++us.requests;
    for (auto& f : faults_) {
      if (f.done || f.unit != unit || index <= static_cast<std::uint64_t>(f.spec.after_requests)) continue;
      ++f.used;
      const bool once = f.spec.kind == FaultKind::drop_connection || f.spec.kind == FaultKind::trip;
      if (once || (f.spec.count > 0 && f.used >= static_cast<std::uint64_t>(f.spec.count))) f.done = true;
      ++us.faults[std::string(to_string(f.spec.kind))];
      switch (f.spec.kind) {
        case FaultKind::no_reply:
          plan.send = false;
          break;
        case FaultKind::late_reply:
          plan.delay_s = std::max(plan.delay_s, f.spec.delay_s);
          break;
        case FaultKind::bad_crc:
          plan.corrupt = true;
          break;
        case FaultKind::drop_connection:
          plan.disconnect = true;
          break;
        case FaultKind::frozen_readback:
          frozen = true;
          break;
        case FaultKind::trip:
          physics_.trip(supply_of_unit(unit), t, f.spec.protection == "ovp" ? Protection::ovp : Protection::ocp);
          break;
        case FaultKind::exception:
          if (plan.send && !plan.disconnect) {
            modbus_reply_exception(ctx, r.bytes, static_cast<unsigned>(f.spec.code));
            return plan;
          }
          break;
      }
    }
  }
  if (!plan.send || plan.disconnect) return plan;  // lost before it was executed
  const int exception = model.before(r.function(), r.address(), r.count(), t, frozen);
  if (exception != 0) {
    modbus_reply_exception(ctx, r.bytes, static_cast<unsigned>(exception));
    return plan;
  }
  modbus_reply(ctx, r.bytes, r.length, model.mapping());
  model.after(r.function(), r.address(), r.count(), t);
  return plan;
}

}  // namespace hh::cage::sim
