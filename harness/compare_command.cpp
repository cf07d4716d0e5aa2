// SPDX-License-Identifier: MIT
// harness compare: two campaigns' calibrations of the same sensors, parameter by parameter with the σ of each
// change, a χ² over all and a verdict — did the magnetometer move between them (docs/compare.md)?
#include <fstream>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "calib_io/run_comparison.hpp"
#include "common/errors.hpp"
#include "harness/command_registry.hpp"
#include "harness/exit_codes.hpp"

namespace hh::cli {
namespace {

struct CompareCliOptions {
  std::string run_a, run_b, html;
  calib_io::CompareOptions compare;
  bool json = false;
};

void print_table(const calib_io::RunComparison& c) {
  fmt::print("A: {}\nB: {}\n", c.run_a, c.run_b);
  if (c.same_cage)
    fmt::print("Same cage file (SHA-256 {}): its common lines are counted once.\n", c.cage_sha256_a.substr(0, 16));
  else
    fmt::print("Different cage files (or none recorded): each run's total σ counts whole.\n");
  for (const auto& s : c.sensors) {
    fmt::print("\n{} ({}{}): {} — χ² = {:.2f}, dof {}, p = {:.3g} (fail below {:g})\n", s.sensor, s.model,
               s.symmetric_gauge ? ", symmetric gauge" : "",
               s.changed ? "CHANGED beyond its uncertainty" : "unchanged", s.chi2, s.dof, s.chi2_p, c.fail_p);
    fmt::print("  largest changes: {}\n", fmt::join(s.largest, ", "));
    fmt::print("  {:<6} {:>13} {:>13} {:>12} {:>11} {:>7}\n", "param", "A", "B", "B - A", "sigma", "z");
    for (const auto& p : s.parameters)
      fmt::print("  {:<6} {:>13.7f} {:>13.7f} {:>+12.3e} {:>11.3e} {:>+7.2f}{}\n", p.name, p.a, p.b, p.difference,
                 p.sigma, p.z, p.unit.empty() ? "" : "  (uT)");
  }
}

int run(const CompareCliOptions& o) {
  const calib_io::RunComparison c = calib_io::compare_runs(o.run_a, o.run_b, o.compare);
  if (!o.html.empty()) {
    std::ofstream out(o.html, std::ios::binary);
    out << calib_io::comparison_html(c);
    out.flush();
    if (!out) throw InputError(fmt::format("--html {}: cannot write the report", o.html));
  }
  if (o.json)
    fmt::print("{}\n", calib_io::comparison_json(c).dump(2));
  else
    print_table(c);
  return c.any_changed() ? exit_code::verdict_failed : exit_code::ok;
}

}  // namespace

void add_compare_command(CLI::App& app, CommandRegistry& registry) {
  auto o = std::make_shared<CompareCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "compare",
      "Compare two runs' calibrations of the same sensors (before and after a vibration test): every "
      "parameter's change with its σ (both runs' total σ, the cage statement's common lines counted once when "
      "both runs used the same cage file), z, a χ² over all and a verdict (docs/compare.md)");
  cmd->add_option("RUN_A", o->run_a, "the earlier run's directory (its results.json)")->required();
  cmd->add_option("RUN_B", o->run_b, "the later run's directory (its results.json)")->required();
  cmd->add_option("--model", o->compare.model,
                  "MODEL: the calibration compared: vector (default), diagonal, full, known_magnitude or joint");
  cmd->add_option("--fail-p", o->compare.fail_p,
                  "P: a sensor whose χ² p-value is below P has changed beyond its uncertainty (exit 5); default "
                  "0.01");
  cmd->add_option("--html", o->html, "FILE: also write a small HTML report, the two calibrations side by side");
  cmd->add_flag("--json", o->json,
                "Print one JSON object ({\"sensors\": {NAME: {model, verdict, chi2, dof, chi2_p, largest, "
                "parameters: [{name, a, b, difference, sigma, z}]}}}) instead of a table");
  cmd->footer(
      "Exit codes: 0 every sensor unchanged; 5 a sensor changed beyond its uncertainty (p < --fail-p); 1 other "
      "failure; 2 bad usage, a missing run directory or results.json, a model absent from a run, or no sensor "
      "in both (the message names the path or key).\n\n"
      "Examples:\n"
      "  harness compare runs/before-vibration runs/after-vibration\n"
      "  harness compare runs/a runs/b --model full --fail-p 0.001 --json\n"
      "  harness compare runs/a runs/b --html compare.html");
  registry.add(cmd, [o] { return run(*o); });
}

}  // namespace hh::cli
