// SPDX-License-Identifier: MIT
// harness: the Helmholtz-cage validation harness command line.
#include <csignal>
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include "calib/errors.hpp"
#include "common/echo.hpp"
#include "common/errors.hpp"
#include "common/version.hpp"
#include "harness/command_registry.hpp"
#include "harness/exit_codes.hpp"

namespace {

// `harness SUBCOMMAND --version` answers as `harness --version` does, at every depth.
void add_version_flags(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    sub->set_version_flag("--version", std::string(hh::version_string()));
    add_version_flags(*sub);
  }
}

}  // namespace

int main(int argc, char** argv) {
  // Past a file-size limit (ulimit -f) a write must fail with EFBIG and be reported like a full disk, not kill
  // the process with the coils on: the store's error then ends the run through the safe stop.
  std::signal(SIGXFSZ, SIG_IGN);
  CLI::App app{"Helmholtz-cage validation harness: command known fields, read magnetometers, calibrate, score."};
  app.set_version_flag("--version", std::string(hh::version_string()));
  app.require_subcommand(1);
  // A parse error echoes the value given: bounded and escaped as every other message.
  app.failure_message(
      [](const CLI::App* a, const CLI::Error& e) { return hh::bounded_message(CLI::FailureMessage::simple(a, e)); });
  app.footer(
      "Exit codes: 0 ok; 1 other failure; 2 bad input (the message names file, line, key or value); "
      "3 data do not determine a calibration; 4 hardware or bus failure (coils de-energised); "
      "5 campaign finished but a check failed; 128+N stopped by signal N after the safe stop. Each command's "
      "--help lists the codes it returns.\n\nExamples:\n"
      "  harness run scenarios/smoke.toml --sim --out runs/smoke\n"
      "  harness sensors read --sim --sensor rm3100 --samples 4");

  hh::cli::CommandRegistry registry;
  hh::cli::add_calibrate_command(app, registry);
  hh::cli::add_apply_command(app, registry);
  hh::cli::add_calibration_command(app, registry);
  hh::cli::add_field_command(app, registry);
  hh::cli::add_orbit_command(app, registry);
  hh::cli::add_sensors_command(app, registry);
  hh::cli::add_cage_command(app, registry);
  hh::cli::add_doctor_command(app, registry);
  hh::cli::add_characterize_command(app, registry);
  hh::cli::add_sim_command(app, registry);
  hh::cli::add_plan_command(app, registry);
  hh::cli::add_run_commands(app, registry);
  add_version_flags(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    fmt::print("{}\n", e.what());  // CLI11 2.1 prints it without the newline
    return hh::exit_code::ok;
  } catch (const CLI::ParseError& e) {
    app.exit(e);  // prints the message and a hint to --help
    return hh::exit_code::bad_input;
  }

  const hh::cli::Action* action = registry.chosen();
  if (!action) {
    fmt::print(stderr, "harness: no command given (see harness --help)\n");
    return hh::exit_code::bad_input;
  }
  try {
    return (*action)();
  } catch (const hh::InputError& e) {
    fmt::print(stderr, "harness: {}\n", hh::bounded_message(e.what()));
    return hh::exit_code::bad_input;
  } catch (const hh::calib::CalibrationRefused& e) {
    fmt::print(stderr, "harness: cannot calibrate: {}\n", hh::bounded_message(e.what()));
    return hh::exit_code::undetermined;
  } catch (const hh::HardwareError& e) {
    fmt::print(stderr, "harness: hardware failure: {}\n", hh::bounded_message(e.what()));
    return hh::exit_code::hardware;
  } catch (const hh::StopRequested& e) {
    fmt::print(stderr, "harness: {}\n", hh::bounded_message(e.what()));
    return hh::exit_code::signal_base + e.signal;
  } catch (const std::logic_error& e) {
    // A library's precondition (std::invalid_argument, std::logic_error) reaching here is a bug of the harness,
    // not of the input: every input is checked and refused as hh::InputError before it gets that far.
    fmt::print(stderr, "harness: internal error (a bug; please report it with the command line): {}\n",
               hh::bounded_message(e.what()));
    return hh::exit_code::failure;
  } catch (const std::exception& e) {
    fmt::print(stderr, "harness: error: {}\n", hh::bounded_message(e.what()));
    return hh::exit_code::failure;
  }
}
