// SPDX-License-Identifier: MIT
#pragma once
// One coil supply on a Modbus bus, described by a SupplyProfile (Riden RD60xx, Hanmatek HM310P, generic).
// Reads the whole state in register blocks (one FC 0x03 for a Riden or an HM310P), never register by register.
#include <memory>

#include "cage/cage_config.hpp"
#include "cage/modbus_bus.hpp"
#include "cage/power_supply.hpp"

namespace hh::cage {

class ModbusSupply final {
 public:
  ModbusSupply(const AxisConfig& axis, std::shared_ptr<ModbusBus> bus, Clock& clock);

  // "supply x"
  [[nodiscard]] const std::string& label() const { return label_; }
  // Reads the model register and checks it against the configured profile; a mismatch throws hh::InputError
  // naming the profile key of the configuration.
  SupplyIdentity identify();
  // Writes the voltage compliance and the current set point, in the order that never lets the operating point
  // overshoot (voltage first when the current grows, current first when it falls).
  void set_point(double voltage_V, double current_A);
  void set_output(bool on);
  [[nodiscard]] SupplyReadback read();
  // Programs the supply's own OVP/OCP (where the profile has them): a hardware backstop under our limits.
  // Returns false when the profile has no such registers.
  bool set_protection_limits(double ovp_V, double ocp_A);
  // The raw register values the last set_point wrote.
  [[nodiscard]] std::uint16_t voltage_set_raw_written() const { return v_raw_; }
  [[nodiscard]] std::uint16_t current_set_raw_written() const { return i_raw_; }

  [[nodiscard]] const SupplyProfile& profile() const { return profile_; }

 private:
  std::uint16_t raw_current(double current_A) const;
  std::uint16_t raw_voltage(double voltage_V) const;
  void write(int address, std::uint16_t value);

  SupplyProfile profile_;
  std::string label_;
  std::string where_profile_;
  int unit_;
  std::shared_ptr<ModbusBus> bus_;
  Clock& clock_;
  std::uint16_t v_raw_ = 0;
  std::uint16_t i_raw_ = 0;
  double last_current_A_ = 0;
};

}  // namespace hh::cage
