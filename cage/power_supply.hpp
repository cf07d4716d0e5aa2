#pragma once
// One programmable supply driving one coil axis in constant current: set the current, set the voltage
// compliance above I·R, output on; read back V, I, CV/CC and protection. The Modbus implementation is
// cage/modbus_supply.hpp; the safety owner (cage/cage.hpp) is the only code that energises through it.
#include <cstdint>
#include <string>
#include <string_view>

namespace hh::cage {

enum class Regulation { unknown, cv, cc };
enum class Protection { none, ovp, ocp, opp, otp, scp, other };
[[nodiscard]] std::string_view to_string(Regulation r);
[[nodiscard]] std::string_view to_string(Protection p);

struct SupplyIdentity {
  std::string model;    // "Riden RD6006 (id 60062)"
  int model_code = -1;  // the ID register, -1 when the profile has none
  std::string detail;   // firmware, serial number where the profile has them
};

struct SupplyReadback {
  double time_s = 0;  // Clock time of the read
  double voltage_set_V = 0;
  double current_set_A = 0;  // signed for a bipolar supply, else >= 0
  double voltage_out_V = 0;
  double current_out_A = 0;
  bool output_on = false;
  Regulation regulation = Regulation::unknown;
  bool regulation_inferred = false;  // the profile has no CV/CC register: judged from the read-backs
  Protection protection = Protection::none;
  std::uint16_t protection_raw = 0;
  std::uint16_t voltage_set_raw = 0;  // the set-point registers as read, to check that a write took
  std::uint16_t current_set_raw = 0;
};

class PowerSupply {
 public:
  virtual ~PowerSupply() = default;
  // "supply x"
  [[nodiscard]] virtual const std::string& label() const = 0;
  // Reads the model register and checks it against the configured profile; a mismatch throws hh::InputError
  // naming the profile key of the configuration.
  virtual SupplyIdentity identify() = 0;
  // Writes the voltage compliance and the current set point, in the order that never lets the operating point
  // overshoot (voltage first when the current grows, current first when it falls). Returns the raw values written.
  virtual void set_point(double voltage_V, double current_A) = 0;
  virtual void set_output(bool on) = 0;
  [[nodiscard]] virtual SupplyReadback read() = 0;
  // Programs the supply's own OVP/OCP (where the profile has them): a hardware backstop under our limits.
  // Returns false when the profile has no such registers.
  virtual bool set_protection_limits(double ovp_V, double ocp_A) = 0;
  // The raw register values the last set_point wrote.
  [[nodiscard]] virtual std::uint16_t voltage_set_raw_written() const = 0;
  [[nodiscard]] virtual std::uint16_t current_set_raw_written() const = 0;
};

}  // namespace hh::cage
