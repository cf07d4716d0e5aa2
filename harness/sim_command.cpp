// SPDX-License-Identifier: MIT
// harness sim: serve the simulated cage over Modbus TCP (gateway-style) and/or RTU on a pty, until a signal.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <unistd.h>

#include "cage/sim/default_cage.hpp"
#include "cage/sim/faults.hpp"
#include "cage/sim/simulated_cage.hpp"
#include "common/clock.hpp"
#include "common/errors.hpp"
#include "common/stop_signal.hpp"
#include "harness/cage_cli.hpp"
#include "harness/command_registry.hpp"
#include "harness/exit_codes.hpp"
#include "runner/campaign_sim_config.hpp"

namespace hh::cli {
namespace {

struct SimOptions {
  std::string cage_file;
  std::string listen;
  bool rtu = false;
  std::string rtu_link;
  bool bind_any = false;
  std::string faults_file;
  std::vector<std::string> fault_flags;
  std::string sim_config;
  std::string sim_profile;
};

bool is_loopback(const std::string& host) { return host == "localhost" || host.starts_with("127.") || host == "::1"; }

int run_sim(const SimOptions& o) {
  const cage::CageConfig config =
      o.cage_file.empty() ? cage::sim::default_cage_config() : load_cage_with_ambient(o.cage_file);
  const cage::sim::SimParameters params =
      !o.sim_profile.empty()
          ? runner::load_sim_cage_parameters(std::string_view(o.sim_profile))
          : runner::load_sim_cage_parameters(
                o.sim_config.empty() ? std::nullopt : std::optional<std::filesystem::path>(o.sim_config));
  std::vector<cage::sim::FaultSpec> faults;
  if (!o.faults_file.empty()) faults = cage::sim::load_faults(o.faults_file);
  for (const auto& flag : o.fault_flags) faults.push_back(cage::sim::parse_fault_flag(flag));

  cage::sim::ServeOptions serve;
  serve.tcp = !o.rtu || !o.listen.empty();
  if (serve.tcp) {
    const std::string listen = o.listen.empty() ? "127.0.0.1:1502" : o.listen;
    const auto colon = listen.rfind(':');
    if (colon == std::string::npos || colon == 0)
      throw InputError(fmt::format("--listen '{}': expected HOST:PORT, e.g. 127.0.0.1:1502", listen));
    serve.tcp_host = listen.substr(0, colon);
    try {
      std::size_t used = 0;
      serve.tcp_port = std::stoi(listen.substr(colon + 1), &used);
      if (used != listen.size() - colon - 1 || serve.tcp_port < 0 || serve.tcp_port > 65535)
        throw std::out_of_range("port");
    } catch (const std::exception&) {
      throw InputError(
          fmt::format("--listen '{}': the port must be a number in [0, 65535] (0: any free port)", listen));
    }
    if (!is_loopback(serve.tcp_host) && !o.bind_any)
      throw InputError(
          fmt::format("--listen '{}': not a loopback address; the simulator answers anyone who connects, "
                      "so pass --bind-any to mean it",
                      listen));
  }
  serve.loopback_only = !o.bind_any;  // checked again on the resolved address
  serve.rtu = o.rtu;
  if (!o.rtu_link.empty()) serve.rtu_link = o.rtu_link;

  stop_signal::install();
  SteadyClock clock;
  cage::sim::SimulatedCage sim(config, params, clock, serve, faults);
  fmt::print("harness sim: cage '{}' ({}): X, Y, Z = {}, {}, {}{}\n", config.name,
             o.cage_file.empty() ? std::string(cage::sim::default_cage_name) : o.cage_file,
             config.axes[0].profile.name, config.axes[1].profile.name, config.axes[2].profile.name,
             config.relay_boards.empty() ? "" : fmt::format(", relay board '{}'", config.relay_boards[0].name));
  if (serve.tcp)
    fmt::print("harness sim: Modbus TCP on {}:{} (units {}, {}, {} = supplies X, Y, Z; {} = relay board)\n",
               serve.tcp_host, sim.tcp_port(), cage::sim::unit_x, cage::sim::unit_y, cage::sim::unit_z,
               cage::sim::unit_relay_board);
  if (serve.rtu)
    fmt::print("harness sim: Modbus RTU on {} (stable link {}; slaves {}, {}, {}, {}; any baud, 8N1)\n",
               sim.rtu_device(), sim.rtu_link(), cage::sim::unit_x, cage::sim::unit_y, cage::sim::unit_z,
               cage::sim::unit_relay_board);
  for (std::size_t k = 0; k < config.auxiliary.size(); ++k)
    fmt::print("harness sim: unit {} = auxiliary channel {} ({})\n",
               cage::sim::unit_first_auxiliary + static_cast<int>(k), config.auxiliary[k].name,
               config.auxiliary[k].supply.profile.name);
  for (const auto& f : faults)
    fmt::print("harness sim: fault {} on {} after {} requests\n", cage::sim::to_string(f.kind), f.target,
               f.after_requests);
  fmt::print("harness sim: serving until SIGINT/SIGTERM\n");
  std::fflush(stdout);
  while (!stop_signal::requested()) clock.sleep_s(0.05);
  const int signal = stop_signal::signal_number();
  fmt::print("harness sim: stopped by signal {}\n", signal);
  std::fflush(stdout);
  return exit_code::signal_base + signal;
}

}  // namespace

void add_sim_command(CLI::App& app, CommandRegistry& registry) {
  auto o = std::make_shared<SimOptions>();
  CLI::App* s = app.add_subcommand(
      "sim",
      "Serve the simulated cage (real Modbus servers with the supplies' register maps, coil physics, faults) "
      "until SIGINT/SIGTERM. One Modbus TCP server answers like a TCP-to-RS-485 gateway: supplies X, Y, Z as "
      "unit ids 1, 2, 3 and the relay board as unit id 10.");
  s->add_option("--cage", o->cage_file,
                "Cage configuration to simulate (default: the built-in cage/examples/sim.toml, three Riden RD6006 "
                "with relay polarity)");
  s->add_option("--listen", o->listen,
                "Modbus TCP address HOST:PORT (default 127.0.0.1:1502; port 0 = any free port)");
  s->add_flag("--rtu", o->rtu,
              "Serve the same bus as Modbus RTU on a pseudo-terminal pair and print its device path (TCP only if "
              "--listen is given too)");
  s->add_option("--rtu-link", o->rtu_link,
                "With --rtu: keep a symlink to the pty here (default: in a temporary directory)");
  s->add_flag("--bind-any", o->bind_any, "Allow a --listen address that is not loopback");
  s->add_option("--faults", o->faults_file,
                "Fault file: [[fault]] tables with kind, target, after_requests, count, ...");
  s->add_option("--fault", o->fault_flags,
                "One fault, e.g. kind=no_reply,target=y,after_requests=10,count=3 (kinds: no_reply, late_reply, "
                "bad_crc, exception, drop_connection, trip, frozen_readback); repeatable");
  auto* sim_config = s->add_option("--sim-config", o->sim_config,
                                   "Simulation config file; its [cage] section sets the simulator's truth");
  s->add_option("--sim-profile", o->sim_profile,
                "A compiled-in simulation profile (ideal, realistic, harsh) instead: its [cage] section "
                "(default: the built-in simulation, = ideal)")
      ->excludes(sim_config);
  s->footer(
      "Exit codes: 128+N stopped by signal N, the normal end (130 Ctrl-C, 143 SIGTERM); 1 other failure (e.g. "
      "the port is in use); 2 bad usage, or a bad cage, fault or simulation file.\n\n"
      "Examples:\n"
      "  harness sim --listen 127.0.0.1:1502\n"
      "  harness sim --listen 127.0.0.1:1502 --sim-profile realistic\n"
      "  harness sim --rtu --listen 127.0.0.1:1502 --faults cage/examples/faults.toml");
  registry.add(s, [o] { return run_sim(*o); });
}

}  // namespace hh::cli
