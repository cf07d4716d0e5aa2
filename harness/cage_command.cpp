// SPDX-License-Identifier: MIT
// harness cage status|set|off: look at, energise, and force off the cage's supplies.
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cage/cage.hpp"
#include "cage/cage_status.hpp"
#include "cage/force_off.hpp"
#include "common/clock.hpp"
#include "common/diagnostic_output.hpp"
#include "common/errors.hpp"
#include "common/stop_signal.hpp"
#include "harness/cage_cli.hpp"
#include "harness/command_registry.hpp"
#include "harness/exit_codes.hpp"

namespace hh::cli {
namespace {

struct StatusOptions {
  std::string cage_file;
  bool json = false;
};

struct SetOptions {
  std::string cage_file;
  std::string field;
  std::optional<double> hold_s;
};

int run_status(const StatusOptions& o) {
  const cage::CageConfig config = cage::load_cage_config(o.cage_file);
  SteadyClock clock;
  const cage::CageStatus status = cage::read_status(config, clock, o.json ? cage::EventSink{} : stderr_event_sink());
  nlohmann::json out;
  out["cage"] = config.name;
  out["file"] = config.file;
  out["supplies"] = nlohmann::json::array();
  if (!o.json) fmt::print("cage '{}' ({})\n", config.name, config.file);
  for (const auto& supply : status.supplies) {
    const cage::AxisConfig& axis = *supply.axis;
    nlohmann::json s;
    s["axis"] = axis.name;
    s["connection"] = axis.endpoint.text();
    s["profile"] = axis.profile.name;
    s["polarity_method"] = std::string(cage::to_string(axis.polarity));
    if (const auto& id = supply.identity) {
      s["model"] = id->model;
      if (id->model_code >= 0) s["model_code"] = id->model_code;
      if (!id->detail.empty()) s["detail"] = id->detail;
    }
    if (const auto& r = supply.readback) {
      s["output_on"] = r->output_on;
      s["voltage_set_V"] = r->voltage_set_V;
      s["current_set_A"] = r->current_set_A;
      s["voltage_out_V"] = r->voltage_out_V;
      s["current_out_A"] = r->current_out_A;
      s["regulation"] = std::string(to_string(r->regulation));
      s["regulation_inferred"] = r->regulation_inferred;
      s["protection"] = std::string(to_string(r->protection));
    }
    if (supply.error_kind != cage::StatusError::none) {
      s["error"] = supply.error;
      if (!o.json) fmt::print("  {}  {:<28} ERROR: {}\n", axis.name, axis.endpoint.text(), supply.error);
    } else if (!o.json) {
      fmt::print("  {}  {:<28} {:<26} {}\n", axis.name, axis.endpoint.text(), supply.identity->model,
                 describe_readback(*supply.readback));
    }
    out["supplies"].push_back(s);
  }
  out["relay_boards"] = nlohmann::json::array();
  for (const auto& board : status.relay_boards) {
    const cage::RelayBoardConfig& board_config = *board.board;
    nlohmann::json b;
    b["name"] = board_config.name;
    b["connection"] = board_config.endpoint.text();
    if (board.closed_relays) b["closed_relays"] = *board.closed_relays;
    if (board.polarity) {
      nlohmann::json polarity;
      std::string text;
      for (const auto& [axis, state] : *board.polarity) {
        polarity[axis] = std::string(cage::to_string(state));
        text += fmt::format("{}{} {}", text.empty() ? "" : ", ", axis, cage::to_string(state));
      }
      b["polarity"] = polarity;
      if (!o.json)
        fmt::print("  relay board {} ({}): closed relays [{}]; polarity: {}\n", board_config.name,
                   board_config.endpoint.text(), fmt::join(*board.closed_relays, ", "), text);
    }
    if (!board.error.empty()) {
      b["error"] = board.error;
      if (!o.json)
        fmt::print("  relay board {} ({}): ERROR: {}\n", board_config.name, board_config.endpoint.text(),
                   board.error);
    }
    out["relay_boards"].push_back(b);
  }
  if (o.json) fmt::print("{}\n", out.dump(2));
  std::fflush(stdout);
  status.throw_first_error();
  return exit_code::ok;
}

// `cage set` and `cage off` report what they did; what they do is the product: their output is best-effort.
void print_result(const cage::FieldResult& r) {
  std::string text = fmt::format(
      "set point [{:.3f}, {:.3f}, {:.3f}] µT (|B| = {:.3f} µT): settled {:.3f} s after the last write{}\n",
      r.commanded_field_uT.x(), r.commanded_field_uT.y(), r.commanded_field_uT.z(), r.commanded_field_uT.norm(),
      r.settle_time_s, r.settle_retries ? fmt::format(" ({} settle retries)", r.settle_retries) : "");
  text += fmt::format("predicted field for the currents set: [{:.3f}, {:.3f}, {:.3f}] µT\n", r.predicted_field_uT.x(),
                      r.predicted_field_uT.y(), r.predicted_field_uT.z());
  for (const auto& a : r.axes)
    text += fmt::format("  {}  current {:+.4f} A, polarity {}, read back {:+.4f} A; supply {}\n", a.axis,
                        a.current_commanded_A,
                        a.polarity_sign > 0   ? "+"
                        : a.polarity_sign < 0 ? "-"
                                              : "open",
                        a.current_readback_A, describe_readback(a.readback));
  diag::write(stdout, text);
}

int run_set(const SetOptions& o) {
  const Eigen::Vector3d field = parse_vector3(o.field, "--field");
  if (o.hold_s && !(*o.hold_s >= 0)) throw InputError(fmt::format("--hold {}: must be >= 0 seconds", *o.hold_s));
  const cage::CageConfig config = load_cage_with_ambient(o.cage_file);
  (void)cage::plan_field(config, field);  // refuse an impossible set point before connecting
  stop_signal::install();
  SteadyClock clock;
  cage::Cage cage(config, clock, stderr_event_sink());
  print_result(cage.apply_field(field));
  if (o.hold_s)
    diag::print(stdout, "holding for {} s (Ctrl-C de-energises now)\n", *o.hold_s);
  else
    diag::print(stdout, "holding until SIGINT/SIGTERM/SIGHUP (Ctrl-C de-energises)\n");
  cage.hold(o.hold_s.value_or(std::numeric_limits<double>::infinity()));
  cage.de_energise();
  diag::print(stdout, "de-energised: outputs off, relays open\n");
  return exit_code::ok;
}

struct OffOptions {
  std::string cage_file;
  bool force = false;
};

int run_off(const OffOptions& o) {
  const cage::CageConfig config = cage::load_cage_config(o.cage_file);
  SteadyClock clock;
  const auto items = cage::force_off(config, clock, stderr_event_sink(),
                                     o.force ? cage::ForceOffLock::even_if_held : cage::ForceOffLock::take);
  bool all_ok = true;
  for (const auto& item : items) {
    diag::print(stdout, "  {:<20} {}  {}\n", item.device, item.ok ? "OFF   " : "FAILED", item.detail);
    all_ok = all_ok && item.ok;
  }
  if (!all_ok)
    throw HardwareError("not every device could be switched off (see above): check those supplies by hand");
  diag::print(stdout, "every supply output off, every polarity relay open\n");
  return exit_code::ok;
}

}  // namespace

void add_cage_command(CLI::App& app, CommandRegistry& registry) {
  CLI::App* cage = app.add_subcommand("cage", "Look at, energise, or force off the cage's coil supplies (Modbus).");
  cage->require_subcommand(1);
  cage->footer(
      "Examples (against `harness sim` in another terminal):\n"
      "  harness cage status --cage cage/examples/sim.toml\n"
      "  harness cage set --cage cage/examples/sim.toml --field -20,30,40 --hold 2");

  auto status = std::make_shared<StatusOptions>();
  CLI::App* s = cage->add_subcommand(
      "status",
      "Print model, set and read-back V/I, output and protection state of every supply, and the relays. "
      "Changes nothing.");
  s->add_option("--cage", status->cage_file, "Cage configuration (TOML), e.g. cage/examples/sim.toml")->required();
  s->add_flag("--json", status->json, "Print one JSON document instead of the table");
  s->footer(
      "Exit codes: 0 every device answered; 1 other failure; 2 bad usage or configuration, or a supply that is "
      "not the configured model; 4 a device did not answer.\n\n"
      "Examples:\n"
      "  harness cage status --cage cage/examples/sim.toml\n"
      "  harness cage status --cage cage/examples/lab-rtu.toml --json");
  registry.add(s, [status] { return run_status(*status); });

  auto set = std::make_shared<SetOptions>();
  CLI::App* e = cage->add_subcommand(
      "set",
      "Energise: solve the currents for a field (µT, cage frame), check every limit, set polarity and "
      "currents, wait until settled, print currents and read-backs, hold, then de-energise. Ctrl-C or SIGTERM "
      "at any moment de-energises (exit 128+N); so does SIGHUP (a closed terminal).");
  e->add_option("--cage", set->cage_file, "Cage configuration (TOML)")->required();
  e->add_option("--field", set->field,
                "Total field X,Y,Z in µT, cage frame, e.g. -20,30,40 (the coils also cancel the configured ambient)")
      ->required();
  e->add_option("--hold", set->hold_s,
                "Seconds to hold the field before de-energising (default: until SIGINT/SIGTERM)");
  e->footer(
      "Exit codes: 0 held, then de-energised; 1 other failure; 2 bad usage or configuration, a field beyond "
      "a limit, or another process drives the cage (its PID named; nothing energised); 4 a device or bus failed, "
      "a trip or a settle timeout (de-energised first); "
      "128+N stopped by signal N (de-energised first).\n\n"
      "Examples:\n"
      "  harness cage set --cage cage/examples/sim.toml --field -20,30,40 --hold 2\n"
      "  harness cage set --cage cage/examples/lab-rtu.toml --field 0,0,0");
  registry.add(e, [set] { return run_set(*set); });

  auto off = std::make_shared<OffOptions>();
  CLI::App* f = cage->add_subcommand(
      "off",
      "Force every supply output off (ramping down within the slew limit) and every polarity relay open, "
      "device by device: for an operator after a crash. Exit 4 if any device could not be reached. A cage "
      "another harness process still drives is refused (exit 2, naming its PID) unless --force.");
  f->add_option("--cage", off->cage_file, "Cage configuration (TOML)")->required();
  f->add_flag("--force", off->force,
              "Switch off even while another live process holds the cage's lock (a hung harness); that process "
              "then stops with a fault. A lock left by a process that died needs no --force");
  f->footer(
      "Exit codes: 0 every output off and every relay open; 1 other failure; 2 bad usage or configuration, or "
      "another process drives the cage (without --force); 4 a device could not be reached (the others were "
      "still switched off).\n\n"
      "Examples:\n"
      "  harness cage off --cage cage/examples/sim.toml\n"
      "  harness cage off --cage cage/examples/sim.toml --force");
  registry.add(f, [off] { return run_off(*off); });
}

}  // namespace hh::cli
