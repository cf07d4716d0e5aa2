#pragma once
// A PowerSupply on a Modbus bus, described by a SupplyProfile (Riden RD60xx, Hanmatek HM310P, generic).
// Reads the whole state in register blocks (one FC 0x03 for a Riden or an HM310P), never register by register.
#include <memory>

#include "cage/cage_config.hpp"
#include "cage/modbus_bus.hpp"
#include "cage/power_supply.hpp"

namespace hh::cage {

class ModbusSupply final : public PowerSupply {
 public:
  ModbusSupply(const AxisConfig& axis, std::shared_ptr<ModbusBus> bus, Clock& clock);

  [[nodiscard]] const std::string& label() const override { return label_; }
  SupplyIdentity identify() override;
  void set_point(double voltage_V, double current_A) override;
  void set_output(bool on) override;
  [[nodiscard]] SupplyReadback read() override;
  bool set_protection_limits(double ovp_V, double ocp_A) override;
  [[nodiscard]] std::uint16_t voltage_set_raw_written() const override { return v_raw_; }
  [[nodiscard]] std::uint16_t current_set_raw_written() const override { return i_raw_; }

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
