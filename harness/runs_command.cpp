// SPDX-License-Identifier: MIT
// harness runs: the runs of a test programme found under directories, newest first, with each sensor's verdict
// and key parameters, as a table, JSON or CSV (docs/compare.md).
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "calib_io/run_listing.hpp"
#include "harness/command_registry.hpp"
#include "harness/exit_codes.hpp"
#include "reports/csv_export.hpp"

namespace hh::cli {
namespace {

struct RunsOptions {
  std::vector<std::string> dirs;
  bool json = false, csv = false;
};

std::string cell(const nlohmann::ordered_json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_number()) return fmt::format("{:.9g}", v.get<double>());
  return v.dump();
}

std::string fixed(const nlohmann::ordered_json& v, int digits) {
  return v.is_number() ? fmt::format("{:.{}f}", v.get<double>(), digits) : std::string("-");
}

int run(const RunsOptions& o) {
  const std::vector<std::string> dirs = o.dirs.empty() ? std::vector<std::string>{"."} : o.dirs;
  const auto runs = calib_io::list_runs(dirs);
  if (o.json) {
    fmt::print("{}\n", calib_io::runs_json(runs).dump(2));
    return exit_code::ok;
  }
  const nlohmann::ordered_json rows = calib_io::runs_records(runs);
  if (o.csv) {
    fmt::print("{}\n", fmt::join(calib_io::kRunsColumns, ","));
    for (const auto& r : rows) {
      std::vector<std::string> fields;
      for (const char* c : calib_io::kRunsColumns) fields.push_back(reports::csv_field(cell(r.at(c))));
      fmt::print("{}\n", fmt::join(fields, ","));
    }
    return exit_code::ok;
  }
  fmt::print("{:<24} {:<12} {:<10} {:<13} {:<8} {:<10} {:<8} {:>27} {:>24} {:>7}  {}\n", "started_utc", "scenario",
             "status", "verdict", "sensor", "s.verdict", "model", "Kc diagonal", "bc (uT)", "U95 uT", "dir");
  for (const auto& r : rows)
    fmt::print("{:<24} {:<12} {:<10} {:<13} {:<8} {:<10} {:<8} {:>27} {:>24} {:>7}  {}\n", cell(r["started_utc"]),
               cell(r["scenario"]), cell(r["status"]), cell(r["verdict"]), cell(r["sensor"]),
               cell(r["sensor_verdict"]), cell(r["model"]),
               fmt::format("{} {} {}", fixed(r["Kc_xx"], 6), fixed(r["Kc_yy"], 6), fixed(r["Kc_zz"], 6)),
               fmt::format("{} {} {}", fixed(r["bc_x_uT"], 3), fixed(r["bc_y_uT"], 3), fixed(r["bc_z_uT"], 3)),
               fixed(r["vector_U95_uT"], 3), cell(r["dir"]));
  return exit_code::ok;
}

}  // namespace

void add_runs_command(CLI::App& app, CommandRegistry& registry) {
  auto o = std::make_shared<RunsOptions>();
  CLI::App* cmd = app.add_subcommand(
      "runs",
      "List the runs found under directories, newest first: scenario, start, status, verdict and each sensor's "
      "verdict, Kc diagonal, bc and U95 of its claim model (docs/compare.md)");
  cmd->add_option("DIR", o->dirs,
                  "directories holding runs (a run: a directory with results.json or run.sqlite); "
                  "default: the current directory");
  cmd->add_flag("--json", o->json,
                "Print one JSON object {\"runs\": [{dir, scenario, started_utc, status, verdict, mode, "
                "cage_sha256, sensors: {NAME: {verdict, model, Kc_diagonal, bc_uT, vector_U95_uT}}}]}");
  cmd->add_flag("--csv", o->csv, "Print CSV, one row per run and sensor (pandas.read_csv)")->excludes("--json");
  cmd->footer(
      "Exit codes: 0 ok; 1 other failure; 2 a directory that does not exist, or a results.json that cannot be "
      "read (the message names it).\n\n"
      "Examples:\n"
      "  harness runs runs/\n"
      "  harness runs runs/ --csv > runs.csv\n"
      "  harness runs runs/sat-fm runs/sat-qm --json");
  registry.add(cmd, [o] { return run(*o); });
}

}  // namespace hh::cli
