// SPDX-License-Identifier: MIT
// `harness run SCENARIO [--sim [--sim-profile NAME | --sim-config FILE]] [--cage FILE] [--out DIR] [--seed N]
// [--realtime] [--live [HOST:]PORT [--live-read-only] [--bind-any]]`, `harness run --resume DIR [--live ...]`,
// `harness report DIR`, `harness export DIR --csv OUTDIR`.
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include <fmt/core.h>

#include "analysis/run_record.hpp"
#include "common/diagnostic_output.hpp"
#include "common/echo.hpp"
#include "common/errors.hpp"
#include "harness/command_registry.hpp"
#include "harness/exit_codes.hpp"
#include "live/live_feed.hpp"
#include "live/live_publisher.hpp"
#include "live/live_server.hpp"
#include "reports/csv_export.hpp"
#include "reports/write_reports.hpp"
#include "runner/campaign_runner.hpp"
#include "store/vocabulary.hpp"

namespace hh::cli {
namespace {

struct RunArgs {
  std::string scenario;
  bool sim = false;
  std::string sim_config;
  std::string sim_profile;
  std::string cage;
  std::string out;
  std::uint64_t seed = 1;
  bool realtime = false;
  std::string resume;
  bool quiet = false;
  bool stop_on_sensor_fault = false;
  std::string live;  // [HOST:]PORT
  bool live_read_only = false;
  bool bind_any = false;
};

// `--live`: the feed, the server (bound before anything is energised: a port in use is exit 2 with the coils
// never on), the publisher the runner reports to, and the control its buttons use.
struct LiveView {
  live::LiveFeed feed;
  runner::RunControl control;
  live::LivePublisher publisher{feed};
  std::unique_ptr<live::LiveServer> server;
};

std::unique_ptr<LiveView> start_live_view(const RunArgs& a, runner::RunRequest& r) {
  if (a.live.empty()) return nullptr;
  auto v = std::make_unique<LiveView>();
  live::LiveServerOptions options;
  options.address = live::parse_listen_address(a.live, a.bind_any);
  options.bind_any = a.bind_any;
  options.read_only = a.live_read_only;
  v->server = std::make_unique<live::LiveServer>(v->feed, a.live_read_only ? nullptr : &v->control, options);
  diag::print(stdout, "harness run: live view at {}{}\n", v->server->url(), a.live_read_only ? " (read-only)" : "");
  if (a.bind_any && !v->server->bound_ip().starts_with("127."))
    diag::print(stderr,
                "harness run: warning: --bind-any: the live view listens on {}:{}, reachable from the network in "
                "plain HTTP; whoever has its URL (with the token) sees the run{}\n",
                v->server->bound_ip(), v->server->port(), a.live_read_only ? "" : " and can pause and abort it");
  r.observer = v->publisher.observer(r.observer);
  if (!a.live_read_only) r.control = &v->control;
  return v;
}

// The exit code for a finished report: 5 when a check failed.
int verdict_code(const analysis::RunAnalysis& a) {
  return a.verdict == store::Verdict::fail ? exit_code::verdict_failed : exit_code::ok;
}

// A summary, not the product (the files are): best-effort, as every diagnostic.
void print_report(const reports::WrittenReports& w) {
  std::string text = fmt::format("verdict: {}\n", to_string(w.analysis.verdict));
  for (const auto& s : w.analysis.sensors) text += fmt::format("  {}: {}\n", s.name, to_string(s.verdict));
  text += fmt::format("results: {}\nreport: {}\n", w.results_json.string(), w.report_html.string());
  diag::write(stdout, text);
}

int run(const RunArgs& a) {
  runner::RunRequest r;
  if (!a.resume.empty()) {
    if (!a.scenario.empty() || a.sim || !a.sim_config.empty() || !a.sim_profile.empty() || !a.cage.empty() ||
        !a.out.empty() || a.realtime)
      throw InputError("--resume DIR takes no scenario or other options: the run's own are used");
    r.resume = a.resume;
  } else {
    if (a.scenario.empty()) throw InputError("give a SCENARIO file, or --resume DIR");
    r.scenario_file = a.scenario;
  }
  r.sim = a.sim;
  if (!a.sim_config.empty()) r.sim_config = a.sim_config;
  if (!a.sim_profile.empty()) r.sim_profile = a.sim_profile;
  if (!a.cage.empty()) r.cage_file = a.cage;
  if (!a.out.empty()) r.out_dir = a.out;
  r.seed = a.seed;
  r.realtime = a.realtime;
  r.progress = !a.quiet;
  r.stop_on_sensor_fault = a.stop_on_sensor_fault;
  const std::unique_ptr<LiveView> live_view = start_live_view(a, r);
  runner::RunOutcome o;
  try {
    o = runner::run_campaign(r);
  } catch (const std::exception& e) {  // refused before energising, or the rig's teardown de-energised
    if (live_view) live_view->publisher.failed(bounded_message(e.what()));
    throw;
  }
  if (live_view) {
    live_view->publisher.finished(o);
    live_view->server->stop();  // the browsers get the final status (2 s at most), then the port closes
  }
  if (o.end == runner::RunEnd::start_not_recorded) {
    // The store failed before the first set point (disk full): nothing was energised, nothing measured.
    if (o.resumed)
      diag::notice(fmt::format(
          "harness run: cannot record the run: {}; the cage is de-energised; nothing new was recorded and "
          "every committed set point is kept: free space, then resume with: harness run --resume {}\n",
          bounded_message(o.reason), o.dir.string()));
    else
      diag::notice(fmt::format(
          "harness run: cannot record the run: {}; the cage is de-energised; nothing was recorded ({}): "
          "free space, then run it again\n",
          bounded_message(o.reason),
          o.dir_removed ? o.dir.string() + " removed again" : "run.sqlite removed from " + o.dir.string()));
    return exit_code::failure;
  }
  if (o.resumed_existing)
    diag::notice(fmt::format("harness run: {} already holds this run (same scenario, cage, mode, seed): {}\n",
                             o.dir.string(),
                             o.end == runner::RunEnd::already_complete
                                 ? "complete, nothing run again; its report is written from the record"
                                 : "resumed after its last committed set point"));
  diag::print(
      stdout,
      "run {}: {} of {} set points in {:.2f} s ({:.2f} s of campaign time for {:.1f} s of settle + dwell asked "
      "for) ({})\n",
      to_string(o.status()), o.setpoints_done, o.setpoints_planned, o.wall_s, o.campaign_s, o.requested_s,
      o.dir.string());
  // A run that ended early still gets its report when it can; when it cannot (the disk that stopped the run
  // is still full) the resume command below matters more.
  std::optional<reports::WrittenReports> w;
  try {
    w = reports::write_reports(o.dir);
    print_report(*w);
  } catch (const std::exception& e) {
    if (o.status() == store::RunStatus::complete) throw;
    diag::notice(fmt::format("harness run: no report: {}\n", bounded_message(e.what())));
  }
  switch (o.end) {
    case runner::RunEnd::complete:
    case runner::RunEnd::already_complete:
      return verdict_code(w->analysis);
    case runner::RunEnd::sensor_fault:
      diag::notice(
          fmt::format("harness run: stopped at {} (--stop-on-sensor-fault); the cage is de-energised; resume with: "
                      "harness run --resume {}\n",
                      o.reason, o.dir.string()));
      return exit_code::hardware;
    case runner::RunEnd::signal:
      diag::notice(fmt::format(
          "harness run: interrupted by signal {}; the cage is de-energised; resume with: harness run --resume {}\n",
          o.signal, o.dir.string()));
      return exit_code::signal_base + o.signal;
    case runner::RunEnd::store_failed:
      diag::notice(fmt::format(
          "harness run: cannot record the run: {}; the cage is de-energised; {}; every committed set point "
          "is kept: free space, then resume with: harness run --resume {}\n",
          bounded_message(o.reason),
          o.status_recorded ? "the run is marked failed" : "the run could not be marked failed", o.dir.string()));
      return exit_code::failure;
    case runner::RunEnd::unexpected_failure:
      diag::notice(fmt::format(
          "harness run: error: {}; the cage is de-energised; the run is marked failed; resume with: harness run "
          "--resume {}\n",
          bounded_message(o.reason), o.dir.string()));
      return exit_code::failure;
    case runner::RunEnd::hardware_failure:
      diag::notice(fmt::format(
          "harness run: hardware failure: {}; the cage is de-energised; resume with: harness run --resume {}\n",
          bounded_message(o.reason), o.dir.string()));
      return exit_code::hardware;
    case runner::RunEnd::start_not_recorded:
      break;  // returned above
  }
  return exit_code::failure;
}

}  // namespace

void add_run_commands(CLI::App& app, CommandRegistry& registry) {
  auto a = std::make_shared<RunArgs>();
  CLI::App* run_cmd =
      app.add_subcommand("run",
                         "Run a campaign scenario: command the cage, sample the magnetometers, record everything in "
                         "DIR/run.sqlite, then write DIR/results.json and DIR/report.html.");
  run_cmd->add_option("SCENARIO", a->scenario, "scenario file (TOML; see scenarios/ and docs/file-formats.md)");
  run_cmd->add_flag("--sim", a->sim,
                    "run against the simulated cage and sensors (real Modbus and MCP2221A protocol, in-process), in "
                    "virtual time unless --realtime");
  run_cmd
      ->add_option("--sim-config", a->sim_config,
                   "FILE: simulation parameters ([cage], [rm3100], [mmc5983], [mcp2221]; scenarios/sim/*.toml "
                   "and docs/simulation.md); instead of a profile")
      ->needs("--sim");
  run_cmd
      ->add_option("--sim-profile", a->sim_profile,
                   "NAME: simulation profile ideal, realistic (the default) or harsh (scenarios/sim/NAME.toml)")
      ->needs("--sim")
      ->excludes("--sim-config");
  run_cmd->add_option("--cage", a->cage, "FILE: cage configuration; overrides the scenario's [campaign] cage");
  run_cmd->add_option(
      "--out", a->out,
      "DIR: run directory (default runs/<UTC timestamp>-<scenario name>/): new, empty, or holding this "
      "same run (same scenario, cage, mode, seed, simulation), which is then resumed");
  run_cmd->add_option("--seed", a->seed, "N: seed of the simulation (default 1)")->capture_default_str();
  run_cmd->add_flag("--realtime", a->realtime, "with --sim: pace the simulation by the wall clock");
  run_cmd->add_option("--resume", a->resume,
                      "DIR: continue an interrupted or failed run after its last committed set point");
  run_cmd->add_flag("--quiet", a->quiet, "no progress display (live warnings are still printed)");
  auto* live = run_cmd->add_option(
      "--live", a->live,
      "[HOST:]PORT: serve the live view (progress, ETA, commanded and measured field, the sphere filling, supplies "
      "with CV/CC, the running fit, warnings; Pause, Resume, Abort) on http://HOST:PORT/ (HOST default "
      "127.0.0.1, loopback only without --bind-any; PORT 0: any free port). The URL printed carries the run's "
      "random token, which every request needs (docs/live-view.md)");
  run_cmd
      ->add_flag("--live-read-only", a->live_read_only,
                 "with --live: the page without the buttons; the control endpoints answer 403 (a second screen)")
      ->needs(live);
  run_cmd
      ->add_flag("--bind-any", a->bind_any,
                 "with --live: allow a HOST that is not loopback (a warning is printed; the token is still needed)")
      ->needs(live);
  run_cmd->add_flag("--stop-on-sensor-fault", a->stop_on_sensor_fault,
                    "end the run (interrupted, resumable; exit 4) after the first set point with a saturated, stale "
                    "or frozen sample");
  run_cmd->footer(
      "Exit codes: 0 complete (verdict pass or no thresholds); 1 other failure (among them run.sqlite that "
      "cannot be written: disk full; run kept and marked failed when possible: --resume); 2 bad usage, scenario, "
      "cage or simulation config (nothing energised); 4 hardware failure, or a sensor fault with "
      "--stop-on-sensor-fault (cage de-energised, run kept: --resume); 5 "
      "complete but a check failed; 128+N interrupted by signal N (cage de-energised, run kept: --resume); the live "
      "view's Abort is Ctrl-C: 130.\n\n"
      "Live view (--live): Pause finishes the current set point and holds the coils at zero until Resume; Abort "
      "stops as SIGINT does (interrupted, resumable, 130). A --live port that cannot be bound (in use) or a "
      "non-loopback HOST without --bind-any is exit 2 before anything is energised.\n\n"
      "Examples:\n"
      "  harness run scenarios/smoke.toml --sim --out runs/smoke\n"
      "  harness run --resume runs/smoke\n"
      "  harness run scenarios/smoke.toml --sim --realtime --live 8080");
  registry.add(run_cmd, [a] { return run(*a); });

  auto report_dir = std::make_shared<std::string>();
  CLI::App* report_cmd =
      app.add_subcommand("report", "Regenerate DIR/results.json and DIR/report.html from DIR/run.sqlite.");
  report_cmd->add_option("DIR", *report_dir, "run directory")->required();
  report_cmd->footer(
      "Exit codes: 0 written (verdict pass, no thresholds or incomplete); 1 other failure; 2 bad usage, or "
      "not a run directory; 5 written, a check failed.\n\n"
      "Example:\n"
      "  harness report runs/smoke");
  registry.add(report_cmd, [report_dir] {
    const reports::WrittenReports w = reports::write_reports(*report_dir);
    print_report(w);
    return verdict_code(w.analysis);
  });

  auto export_dir = std::make_shared<std::string>();
  auto csv_dir = std::make_shared<std::string>();
  CLI::App* export_cmd = app.add_subcommand(
      "export",
      "Write a run's tables as CSV files for pandas or MATLAB (setpoints, samples, readbacks, events, "
      "metadata; true_fields and truth for simulated runs).");
  export_cmd->add_option("DIR", *export_dir, "run directory")->required();
  export_cmd->add_option("--csv", *csv_dir, "OUTDIR: where the CSV files go (created)")->required();
  export_cmd->footer(
      "Exit codes: 0 written; 1 other failure (e.g. OUTDIR cannot be written); 2 bad usage, or not a run "
      "directory.\n\n"
      "Example:\n"
      "  harness export runs/smoke --csv runs/smoke/csv");
  registry.add(export_cmd, [export_dir, csv_dir] {
    for (const auto& f : reports::export_csv(analysis::load_run(*export_dir), *csv_dir))
      diag::print(stdout, "{}\n", f.string());
    return exit_code::ok;
  });
}

}  // namespace hh::cli
