// SPDX-License-Identifier: MIT
// harness calibration export CALIBRATION --format json|c|csv [--sensor NAME --model MODEL] [--name IDENT]
//   [--out FILE]
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include <fmt/core.h>

#include "calib_io/c_header.hpp"
#include "calib_io/c_text.hpp"
#include "calib_io/calibration_file.hpp"
#include "calib_io/calibration_json.hpp"
#include "common/echo.hpp"
#include "common/errors.hpp"
#include "common/time_format.hpp"
#include "harness/command_registry.hpp"
#include "harness/exit_codes.hpp"

namespace hh::cli {
namespace {

struct ExportArgs {
  std::string calibration;
  std::string format;
  std::string sensor;
  std::string model;
  std::string name = "magnetometer";
  std::string out = "-";
};

int run_export(const ExportArgs& a) {
  if (!calib_io::is_c_identifier_prefix(a.name))
    throw InputError(fmt::format(
        "--name {}: must be a C identifier of at most 40 characters (letters, digits, _; not a digit first; not "
        "reserved: no leading __ or _ and a capital)",
        echo(a.name)));
  const calib_io::LoadedCalibration c = calib_io::load_calibration(a.calibration, a.sensor, a.model);
  const std::string now = utc_iso8601(std::chrono::system_clock::now());
  const std::string text = a.format == "c"      ? calib_io::c_header(c, a.name, now)
                           : a.format == "json" ? calib_io::export_json(c, now).dump(2) + "\n"
                                                : calib_io::export_csv(c);
  std::FILE* out = a.out == "-" ? stdout : std::fopen(a.out.c_str(), "w");
  if (!out) throw InputError(fmt::format("{}: cannot write", a.out));
  const bool ok = std::fwrite(text.data(), 1, text.size(), out) == text.size();
  if (out != stdout ? std::fclose(out) != 0 || !ok : std::fflush(out) != 0 || !ok)
    throw InputError(fmt::format("{}: write error", a.out));
  return exit_code::ok;
}

}  // namespace

void add_calibration_command(CLI::App& app, CommandRegistry& registry) {
  CLI::App* group = app.add_subcommand("calibration", "Deliver a calibration: export it for flight software.");
  group->require_subcommand(1);
  auto args = std::make_shared<ExportArgs>();
  CLI::App* cmd = group->add_subcommand(
      "export", "Write a calibration as a C99 header, a documented JSON, or a CSV of its numbers with their σ.");
  cmd->add_option("CALIBRATION", args->calibration,
                  "the JSON of harness calibrate --json, or a campaign's results.json (then --sensor, --model)")
      ->required();
  cmd->add_option("--format", args->format,
                  "c: a self-contained C99 header (constants, σ in comments, units, provenance, static inline "
                  "apply functions in double and float); json: schema helmholtz-harness-calibration with "
                  "schema_version; csv: quantity,row,column,value,sigma,unit")
      ->required()
      ->check(CLI::IsMember({"json", "c", "csv"}));
  cmd->add_option("--sensor", args->sensor, "NAME: the sensor in a results.json (needed when it holds several)");
  cmd->add_option("--model", args->model, "MODEL: the calibration in a results.json (default vector)");
  cmd->add_option("--name", args->name, "IDENT: prefix of the C identifiers (rm3100 gives rm3100_apply)")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "FILE: where to write (default -: standard output)")->capture_default_str();
  cmd->footer(
      "Exit codes: 0 ok; 2 a file missing or malformed, a key missing, or a bad --name (named); 1 anything else.\n\n"
      "Examples:\n"
      "  harness calibration export cal.json --format c --name rm3100 --out rm3100_calibration.h\n"
      "  harness calibration export run/results.json --sensor mmc5983 --model vector --format json");
  registry.add(cmd, [args] { return run_export(*args); });
}

}  // namespace hh::cli
