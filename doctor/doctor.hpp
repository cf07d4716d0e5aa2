// SPDX-License-Identifier: MIT
#pragma once
// `harness doctor`: the pre-flight checklist of a lab set-up, or of its simulated twin (--sim). The host (USB
// bridge, hidraw permissions, the kernel driver, i2c-dev, serial ports), then the supplies, the magnetometers,
// and, at a small safe current, the coils and relays. Every way out leaves the coils de-energised.
#include <filesystem>
#include <optional>
#include <vector>

#include "cage/sim/faults.hpp"
#include "doctor/check.hpp"

namespace hh::doctor {

struct DoctorOptions {
  std::optional<std::filesystem::path> cage_file;
  std::optional<std::filesystem::path> scenario_file;  // the bus and the sensors' settings (needs cage_file)
  bool sim = false;
  std::optional<std::filesystem::path> sim_config;  // --sim: the simulation (chip faults, cage truth)
  std::vector<cage::sim::FaultSpec> faults;         // --sim: Modbus faults of the simulated cage
};

struct DoctorReport {
  std::vector<Finding> checks;
  [[nodiscard]] bool any(Status s) const;
};

// Bad input (files, options) is thrown as hh::InputError before anything is touched; device failures are
// checks that fail.
[[nodiscard]] DoctorReport run_doctor(const DoctorOptions& options);

}  // namespace hh::doctor
