// SPDX-License-Identifier: MIT
#pragma once
// Register maps of the programmable supplies the harness drives (docs/hardware.md, "Riden RD60xx" and
// "Hanmatek HM310P / HM305P"). One struct
// describes every profile, so the driver (and the simulator) handle the Riden, Hanmatek and a user-written
// `generic` map with the same code. Scales are register counts per physical unit (raw = value · scale).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hh::cage {

enum class SupplyFamily { riden, hanmatek, generic };

// How the protection register reads.
enum class ProtectionEncoding {
  none,        // the profile has no protection register
  enumerated,  // Riden reg 16: 0 none, 1 OVP, 2 OCP
  bits,        // Hanmatek reg 0x0002: bit0 OVP, bit1 OCP, bit2 OPP, bit3 OTP, bit4 SCP
};

struct RegisterBlock {
  int function = 3;  // 3 = read holding registers, 4 = read input registers
  int start = 0;
  int count = 0;
};

struct SupplyProfile {
  std::string name;        // "riden-rd6006"
  std::string model_name;  // "Riden RD6006"
  SupplyFamily family = SupplyFamily::generic;

  // Identity: the model register and the range of codes that match this profile.
  std::optional<int> id_register;
  int id_min = 0;
  int id_max = 0;

  // Holding (or input, see read_function) register addresses, 0-based as on the wire.
  int voltage_set = 0;
  int current_set = 0;
  int voltage_out = 0;
  int current_out = 0;
  int output_enable = 0;
  std::optional<int> protection;
  ProtectionEncoding protection_encoding = ProtectionEncoding::none;
  std::optional<int> cv_cc;  // 0 CV, 1 CC (Riden reg 17); absent: inferred from the read-backs
  std::optional<int> ovp;    // active over-voltage limit (Riden M0 OVP, reg 82; Hanmatek 0x0020)
  std::optional<int> ocp;    // active over-current limit (Riden M0 OCP, reg 83; Hanmatek 0x0021)

  double voltage_scale = 100;    // counts per V
  double current_scale = 1000;   // counts per A
  int measurement_function = 3;  // reads of the measured values (V/I out, protection, CV/CC): 3 holding, 4 input
  bool write_multiple = true;    // FC 0x10 allowed for adjacent registers; false: FC 0x06 only (Hanmatek)
  bool signed_current = false;   // two's-complement current set point and read-back: a bipolar supply

  double max_voltage_V = 60;  // the device's rating
  double max_current_A = 6;
  double min_query_interval_s = 0.12;  // stock Riden firmware copes with fewer than 10 queries/s

  // Register blocks the driver reads to learn the whole state (set points, read-backs, output, protection):
  // per read function, one block when the registers span at most 125, otherwise runs with small gaps merged.
  [[nodiscard]] std::vector<RegisterBlock> status_blocks() const;
  // Smallest current / voltage step the set-point registers can express.
  [[nodiscard]] double current_step_A() const { return 1.0 / current_scale; }
  [[nodiscard]] double voltage_step_V() const { return 1.0 / voltage_scale; }
};

// The built-in profiles: riden-rd6006, riden-rd6006p, riden-rd6012, riden-rd6018, riden-rd6024, hm310p,
// hm305p. nullptr for any other name ("generic" is built from the configuration file).
[[nodiscard]] const SupplyProfile* builtin_profile(std::string_view name);
[[nodiscard]] std::vector<std::string> builtin_profile_names();
// The built-in profile of the configured one's family whose model-code range holds `code` (an RD6012's 60121
// under a configured riden-rd6006), or nullptr when none does or the family has no model register.
[[nodiscard]] const SupplyProfile* detect_builtin_profile(const SupplyProfile& configured, int code);
// Human name for a model code read from the ID register ("RD6012 (60121)"), or the bare code.
[[nodiscard]] std::string describe_model_code(const SupplyProfile& profile, int code);

}  // namespace hh::cage
