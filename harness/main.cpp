// SPDX-License-Identifier: MIT
// harness: the Helmholtz-cage validation harness command line.
#include <csignal>
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <stdio_ext.h>

#include "calib/errors.hpp"
#include "common/diagnostic_output.hpp"
#include "common/echo.hpp"
#include "common/errors.hpp"
#include "common/version.hpp"
#include "harness/command_registry.hpp"
#include "harness/exit_codes.hpp"
#include "harness/option_checks.hpp"

namespace {

// `harness SUBCOMMAND --version` answers as `harness --version` does, at every depth.
void add_version_flags(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    sub->set_version_flag("--version", std::string(hh::version_string()));
    add_version_flags(*sub);
  }
}

// The command's own exit code, unless what it produced on standard output could not be written whole (a full
// disk, the reader gone): then 1. Diagnostics written with hh::diag are not products and never count here.
int with_output_checked(int code) noexcept {
  if (code != hh::exit_code::ok && code != hh::exit_code::verdict_failed) return code;
  if (std::fflush(stdout) == 0 && !std::ferror(stdout)) return code;
  hh::diag::print(stderr,
                  "harness: standard output could not be written whole (disk full, or its reader went away)\n");
  std::clearerr(stdout);
  ::__fpurge(stdout);
  return hh::exit_code::failure;
}

// The error handlers print with hh::diag, which never throws: a handler that threw while printing (stderr
// closed) ended the process in std::terminate, SIGABRT, with the run record left `running`.
int run_action(const hh::cli::Action& action) noexcept {
  try {
    return with_output_checked(action());
  } catch (const hh::InputError& e) {
    hh::diag::print(stderr, "harness: {}\n", hh::bounded_message(e.what()));
    return hh::exit_code::bad_input;
  } catch (const hh::calib::CalibrationRefused& e) {
    hh::diag::print(stderr, "harness: cannot calibrate: {}\n", hh::bounded_message(e.what()));
    return hh::exit_code::undetermined;
  } catch (const hh::HardwareError& e) {
    hh::diag::print(stderr, "harness: hardware failure: {}\n", hh::bounded_message(e.what()));
    return hh::exit_code::hardware;
  } catch (const hh::StopRequested& e) {
    hh::diag::print(stderr, "harness: {}\n", hh::bounded_message(e.what()));
    return hh::exit_code::signal_base + e.signal;
  } catch (const std::logic_error& e) {
    // A library's precondition (std::invalid_argument, std::logic_error) reaching here is a bug of the harness,
    // not of the input: every input is checked and refused as hh::InputError before it gets that far.
    hh::diag::print(stderr, "harness: internal error (a bug; please report it with the command line): {}\n",
                    hh::bounded_message(e.what()));
    return hh::exit_code::failure;
  } catch (const std::exception& e) {
    hh::diag::print(stderr, "harness: error: {}\n", hh::bounded_message(e.what()));
    return hh::exit_code::failure;
  } catch (...) {
    hh::diag::print(stderr,
                    "harness: internal error (a bug; please report it with the command line): an "
                    "exception of unknown type\n");
    return hh::exit_code::failure;
  }
}

int harness_main(int argc, char** argv) {
  hh::diag::keep_standard_descriptors_open();
  // A reader that goes away (`harness ... | head`) makes a write fail with EPIPE instead of killing the process
  // (with the coils on, or half way through `cage off`): every command, not only those that install the stop
  // signal's handlers.
  std::signal(SIGPIPE, SIG_IGN);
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
  hh::cli::add_compare_command(app, registry);
  hh::cli::add_runs_command(app, registry);
  add_version_flags(app);
  hh::cli::refuse_empty_values(app);  // `--lat ''` is not the equator, `--live ''` not "no live view"

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    std::fputs((std::string(e.what()) + "\n").c_str(), stdout);  // CLI11 2.1 prints it without the newline
    return with_output_checked(hh::exit_code::ok);
  } catch (const CLI::ParseError& e) {
    app.exit(e);  // prints the message and a hint to --help
    return hh::exit_code::bad_input;
  }

  const hh::cli::Action* action = registry.chosen();
  if (!action) {
    hh::diag::print(stderr, "harness: no command given (see harness --help)\n");
    return hh::exit_code::bad_input;
  }
  return run_action(*action);
}

}  // namespace

int main(int argc, char** argv) {
  // Setting up the command line (the options, their texts) can throw too (memory): reported like any other failure.
  try {
    return harness_main(argc, argv);
  } catch (...) {
    std::fputs(
        "harness: internal error (a bug; please report it with the command line): setting up the command "
        "line failed\n",
        stderr);
    return hh::exit_code::failure;
  }
}
