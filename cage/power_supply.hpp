// SPDX-License-Identifier: MIT
#pragma once
// What a programmable supply driving one coil axis in constant current is and reports: its identity and one
// read-back of V, I, CV/CC and protection. The driver is cage/modbus_supply.hpp (every supply the harness
// knows speaks Modbus); the safety owner (cage/cage.hpp) is the only code that energises through it.
#include <cstdint>
#include <string>
#include <string_view>

#include "vocabulary/readback.hpp"

namespace hh::cage {

// What a read-back says (vocabulary/readback.hpp): the regulation and the protection tripped, with their texts.
using hh::Protection;
using hh::Regulation;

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

}  // namespace hh::cage
