// SPDX-License-Identifier: MIT
#pragma once
// Fault injection for the simulated cage: what cheap supplies and buses really do (docs/hardware.md, "Modbus
// and its failures"): silence, late replies, corrupted frames, exception replies, dropped links, supply trips, frozen
// read-backs. Given in a TOML file ([[fault]] tables) or as flags ("kind=no_reply,target=y,count=3").
#include <string>
#include <string_view>
#include <vector>

#include "common/toml_config.hpp"

namespace hh::cage::sim {

enum class FaultKind {
  no_reply,         // the request is lost: no reply, not executed (count = 0: silent for good)
  late_reply,       // executed; the reply leaves delay_s late
  bad_crc,          // executed; the reply is corrupted (RTU: its CRC; TCP, which has no CRC: its MBAP transaction id)
  exception,        // not executed; exception reply with `code`
  drop_connection,  // TCP: the connection is closed; RTU: the serial port vanishes and comes back (USB re-plug)
  trip,             // the supply trips (`protection` = "ocp" or "ovp"): output off, protection flag set
  frozen_readback,  // the measured registers (V/I out, CV/CC, protection) stop updating for `count` requests
};
[[nodiscard]] std::string_view to_string(FaultKind kind);

struct FaultSpec {
  FaultKind kind = FaultKind::no_reply;
  std::string target = "x";        // "x", "y", "z" (the supplies), "relay" (the relay board) or "auxiliary.NAME"
  int after_requests = 0;          // fires on the request after this many to the target
  int count = 1;                   // requests affected (0: all from then on) — for no_reply, late_reply, bad_crc,
                                   // exception, frozen_readback
  double delay_s = 1.0;            // late_reply (real time: libmodbus timeouts are real time)
  int code = 4;                    // exception code
  std::string protection = "ocp";  // trip
};

// One fault from a table ([[fault]] entry or flag). Unknown keys and impossible values are refused.
[[nodiscard]] FaultSpec parse_fault(const TomlSection& table);
// All [[fault]] tables of a file.
[[nodiscard]] std::vector<FaultSpec> load_faults(const std::filesystem::path& file);
// "kind=no_reply,target=y,after_requests=10,count=3"
[[nodiscard]] FaultSpec parse_fault_flag(std::string_view flag);

}  // namespace hh::cage::sim
