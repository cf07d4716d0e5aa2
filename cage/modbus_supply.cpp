// SPDX-License-Identifier: MIT
#include "cage/modbus_supply.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>

#include "common/errors.hpp"

namespace hh::cage {

ModbusSupply::ModbusSupply(const AxisConfig& axis, std::shared_ptr<ModbusBus> bus, Clock& clock)
    : profile_(axis.profile),
      label_("supply " + axis.name),
      where_profile_(axis.where_profile),
      unit_(axis.endpoint.unit),
      bus_(std::move(bus)),
      clock_(clock) {
  bus_->set_min_query_interval(unit_, axis.min_query_interval_s);
}

std::uint16_t ModbusSupply::raw_current(double current_A) const {
  const double raw = std::round(current_A * profile_.current_scale);
  if (profile_.signed_current) {
    const auto clamped = static_cast<std::int16_t>(std::clamp(raw, -32768.0, 32767.0));
    return static_cast<std::uint16_t>(clamped);
  }
  return static_cast<std::uint16_t>(std::clamp(raw, 0.0, 65535.0));
}

std::uint16_t ModbusSupply::raw_voltage(double voltage_V) const {
  return static_cast<std::uint16_t>(std::clamp(std::round(voltage_V * profile_.voltage_scale), 0.0, 65535.0));
}

void ModbusSupply::write(int address, std::uint16_t value) { bus_->write_register(unit_, address, value, label_); }

SupplyIdentity ModbusSupply::identify() {
  SupplyIdentity id;
  if (!profile_.id_register) {
    id.model = profile_.model_name;
    return id;
  }
  if (profile_.family == SupplyFamily::riden) {
    // 0 model, 1-2 serial number, 3 firmware ×100
    const auto regs = bus_->read_registers(unit_, 3, 0, 4, label_);
    id.model_code = regs[0];
    id.detail = fmt::format("serial {:08}, firmware {:.2f}", (static_cast<std::uint32_t>(regs[1]) << 16) | regs[2],
                            regs[3] / 100.0);
  } else {
    id.model_code = bus_->read_registers(unit_, 3, *profile_.id_register, 1, label_)[0];
  }
  id.model = describe_model_code(profile_, id.model_code);
  if (id.model_code < profile_.id_min || id.model_code > profile_.id_max)
    throw InputError(
        fmt::format("{}: profile {} expects model code {}, but {} at unit {} reports {}: fix the profile "
                    "or the connection",
                    where_profile_, profile_.name,
                    profile_.id_min == profile_.id_max ? fmt::format("{}", profile_.id_min)
                                                       : fmt::format("{}..{}", profile_.id_min, profile_.id_max),
                    label_, unit_, id.model));
  return id;
}

void ModbusSupply::set_point(double voltage_V, double current_A) {
  const std::uint16_t v = raw_voltage(voltage_V);
  const std::uint16_t i = raw_current(current_A);
  if (profile_.write_multiple && profile_.current_set == profile_.voltage_set + 1) {
    bus_->write_registers(unit_, profile_.voltage_set, {v, i}, label_);
  } else if (profile_.write_multiple && profile_.voltage_set == profile_.current_set + 1) {
    bus_->write_registers(unit_, profile_.current_set, {i, v}, label_);
  } else if (std::abs(current_A) >= std::abs(last_current_A_)) {
    write(profile_.voltage_set, v);  // compliance first, so the current never runs into the old, lower limit
    write(profile_.current_set, i);
  } else {
    write(profile_.current_set, i);
    write(profile_.voltage_set, v);
  }
  v_raw_ = v;
  i_raw_ = i;
  last_current_A_ = current_A;
}

void ModbusSupply::set_output(bool on) { write(profile_.output_enable, on ? 1 : 0); }

bool ModbusSupply::set_protection_limits(double ovp_V, double ocp_A) {
  if (!profile_.ovp || !profile_.ocp) return false;
  const std::uint16_t v = raw_voltage(ovp_V);
  const auto i = static_cast<std::uint16_t>(std::clamp(std::ceil(ocp_A * profile_.current_scale), 0.0, 65535.0));
  if (profile_.write_multiple && *profile_.ocp == *profile_.ovp + 1) {
    bus_->write_registers(unit_, *profile_.ovp, {v, i}, label_);
  } else {
    write(*profile_.ovp, v);
    write(*profile_.ocp, i);
  }
  return true;
}

SupplyReadback ModbusSupply::read() {
  std::map<std::pair<int, int>, std::uint16_t> regs;  // (function, address) -> value
  for (const auto& block : profile_.status_blocks()) {
    const auto values = bus_->read_registers(unit_, block.function, block.start, block.count, label_);
    for (int k = 0; k < block.count; ++k)
      regs[{block.function, block.start + k}] = values[static_cast<std::size_t>(k)];
  }
  const int mf = profile_.measurement_function;
  auto current = [&](std::uint16_t raw) {
    const double counts = profile_.signed_current ? static_cast<double>(static_cast<std::int16_t>(raw)) : raw;
    return counts / profile_.current_scale;
  };
  SupplyReadback r;
  r.time_s = clock_.now_s();
  r.voltage_set_raw = regs.at({3, profile_.voltage_set});
  r.current_set_raw = regs.at({3, profile_.current_set});
  r.voltage_set_V = r.voltage_set_raw / profile_.voltage_scale;
  r.current_set_A = current(r.current_set_raw);
  r.voltage_out_V = regs.at({mf, profile_.voltage_out}) / profile_.voltage_scale;
  r.current_out_A = current(regs.at({mf, profile_.current_out}));
  r.output_on = regs.at({3, profile_.output_enable}) != 0;
  if (profile_.protection) {
    r.protection_raw = regs.at({mf, *profile_.protection});
    const std::uint16_t p = r.protection_raw;
    if (p == 0)
      r.protection = Protection::none;
    else if (profile_.protection_encoding == ProtectionEncoding::enumerated)
      r.protection = p == 1 ? Protection::ovp : p == 2 ? Protection::ocp : Protection::other;
    else
      r.protection = (p & 1)    ? Protection::ovp
                     : (p & 2)  ? Protection::ocp
                     : (p & 4)  ? Protection::opp
                     : (p & 8)  ? Protection::otp
                     : (p & 16) ? Protection::scp
                                : Protection::other;
  }
  if (profile_.cv_cc) {
    r.regulation = regs.at({mf, *profile_.cv_cc}) ? Regulation::cc : Regulation::cv;
  } else if (r.output_on) {
    // No CV/CC register: in CC the output current sits at its set point and the voltage below its set point.
    r.regulation_inferred = true;
    const bool at_current = std::abs(r.current_out_A) >= std::abs(r.current_set_A) - 3 * profile_.current_step_A();
    const bool below_voltage = r.voltage_out_V < r.voltage_set_V - 3 * profile_.voltage_step_V();
    r.regulation = at_current && below_voltage ? Regulation::cc : Regulation::cv;
  }
  return r;
}

}  // namespace hh::cage
