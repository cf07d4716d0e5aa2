// SPDX-License-Identifier: MIT
// `harness doctor [--cage FILE] [--scenario FILE] [--sim] [--json]`: the pre-flight checklist of a lab set-up.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "doctor/doctor.hpp"
#include "harness/command_registry.hpp"
#include "harness/exit_codes.hpp"

namespace hh::cli {
namespace {

struct DoctorArgs {
  std::string cage_file;
  std::string scenario_file;
  bool sim = false;
  bool json = false;
  std::string sim_config;
  std::vector<std::string> fault_flags;
};

int run_doctor(const DoctorArgs& a) {
  doctor::DoctorOptions o;
  if (!a.cage_file.empty()) o.cage_file = a.cage_file;
  if (!a.scenario_file.empty()) o.scenario_file = a.scenario_file;
  o.sim = a.sim;
  if (!a.sim_config.empty()) o.sim_config = a.sim_config;
  for (const auto& flag : a.fault_flags) o.faults.push_back(cage::sim::parse_fault_flag(flag));
  const doctor::DoctorReport report = doctor::run_doctor(o);
  const bool failed = report.any(doctor::Status::fail);
  const std::string verdict = failed ? "fail" : report.any(doctor::Status::warn) ? "warn" : "pass";
  if (a.json) {
    nlohmann::json j;
    j["result"] = verdict;
    j["checks"] = nlohmann::json::array();
    for (const auto& c : report.checks)
      j["checks"].push_back({{"name", c.name},
                             {"status", std::string(doctor::to_string(c.status))},
                             {"detail", c.detail},
                             {"fix", c.fix}});
    fmt::print("{}\n", j.dump(2));
  } else {
    for (const auto& c : report.checks) {
      fmt::print("{:<4}  {:<22} {}\n", doctor::to_string(c.status), c.name, c.detail);
      if (!c.fix.empty()) fmt::print("      {:<22} fix: {}\n", "", c.fix);
    }
    fmt::print("doctor: {}\n", failed              ? "something failed (fixes above); the coils are de-energised"
                               : verdict == "warn" ? "nothing failed; see the warnings"
                                                   : "everything passed");
  }
  std::fflush(stdout);
  return failed ? exit_code::hardware : exit_code::ok;
}

}  // namespace

void add_doctor_command(CLI::App& app, CommandRegistry& registry) {
  auto a = std::make_shared<DoctorArgs>();
  CLI::App* d = app.add_subcommand(
      "doctor",
      "Pre-flight checklist: MCP2221A bridges, hidraw access and the udev rule, the kernel's hid_mcp2221 driver, "
      "i2c-dev buses, the cage file's serial ports, every supply's model, firmware and OVP/OCP, both "
      "magnetometers' identity and self-test, and at a small safe current each coil's resistance and each relay "
      "pair's polarity, and the ambient field with the coils off. One line per check (pass, warn, fail), with the "
      "fix for every warn and fail.");
  d->add_option("--cage", a->cage_file, "Cage configuration (TOML): adds the serial-port, supply and coil checks");
  d->add_option("--scenario", a->scenario_file, "Scenario (TOML): the sensors' bus and settings (needs --cage)");
  d->add_flag("--sim", a->sim, "Check the simulated twin instead of the lab (no USB, permission or port checks)");
  d->add_option("--sim-config", a->sim_config,
                "With --sim: the simulation config (e.g. a chip fault: [rm3100] fault = \"nack\"; default: ideal)");
  d->add_option("--fault", a->fault_flags,
                "With --sim: a Modbus fault of the simulated cage, as for `harness sim`, e.g. "
                "kind=no_reply,target=y,count=0 (repeatable)");
  d->add_flag("--json", a->json, "Print one JSON document: {result, checks: [{name, status, detail, fix}]}");
  d->footer(
      "Exit codes: 0 nothing failed (warnings allowed); 1 other failure; 2 bad usage or input file; 4 a check "
      "failed (the coils are de-energised first).\n\n"
      "Examples:\n"
      "  harness doctor --sim --cage cage/examples/sim.toml\n"
      "  harness doctor --cage cage/examples/lab-rtu.toml --json");
  registry.add(d, [a] { return run_doctor(*a); });
}

}  // namespace hh::cli
