// SPDX-License-Identifier: MIT
// harness plan: what a campaign will give before anything is energised — each model's predicted σ of every
// calibration parameter, the predicted U95 of a calibrated reading, the planned duration and what each step is
// worth (docs/planning.md). The runner plans the campaign as `harness run` would; the analysis predicts.
#include <cmath>
#include <optional>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "analysis/design_prediction.hpp"
#include "cage/current_plan.hpp"
#include "common/eigen_json.hpp"
#include "common/errors.hpp"
#include "harness/command_registry.hpp"
#include "harness/exit_codes.hpp"
#include "runner/campaign_session.hpp"
#include "runner/stated_sensor.hpp"

namespace hh::cli {
namespace {

struct PlanOptions {
  std::string scenario, cage, sim_config, sim_profile;
  bool json = false;
  bool no_leverage = false;
};

// The campaign as the runner plans it, set point by set point, as the analysis will see it.
analysis::Design design_of(const runner::RunPlan& plan) {
  analysis::Design d;
  for (const scenarios::PlannedSetpoint& p : plan.scenario.setpoints) {
    analysis::DesignSetpoint& s = d.setpoints.emplace_back();
    if (p.coils_off) {
      s.field_uT = plan.cage.ambient_uT();
    } else {
      const cage::CurrentPlan c = cage::plan_field(plan.cage, p.field_uT);
      s.field_uT = c.predicted_field_uT;
      s.current_A = c.currents_A;
    }
    s.samples = p.samples;
    s.time_s = p.settle_s + p.dwell_s;
    s.role = p.role;
    s.step = p.step_index;
    s.step_kind = p.step_kind;
  }
  d.cage = analysis::stated_cage_of_text(plan.cage_text, plan.cage_path);
  for (const runner::StatedSensor& s : runner::stated_sensors(plan.scenario, plan.sim_config))
    d.sensors.push_back({s.name, s.noise_sigma_uT, s.K, s.b_uT});
  return d;
}

nlohmann::json ratio(double r) { return std::isfinite(r) ? nlohmann::json(r) : nlohmann::json(nullptr); }

std::string ratio_text(double r) { return std::isfinite(r) ? fmt::format("{:.2f}", r) : "undetermined"; }

nlohmann::ordered_json to_json(const runner::RunPlan& plan, const analysis::Design& d,
                               const analysis::DesignPrediction& p, const std::string& noise_source) {
  nlohmann::ordered_json j;
  j["scenario"] = plan.scenario.name;
  j["scenario_file"] = plan.scenario.file.string();
  j["cage_file"] = plan.cage_path;
  j["cage_uncertainty_source"] =
      d.cage && d.cage->uncertainty ? nlohmann::json(d.cage->uncertainty->source) : nlohmann::json(nullptr);
  j["noise_source"] = noise_source;
  j["method"] =
      "linearised budget (metrology::propagate_budget) of the analysis's own fits on noise-free data of "
      "the design: the noise line is the Cramér–Rao bound";
  j["duration_s"] = plan.scenario.planned_s();
  j["setpoints"] = plan.scenario.setpoints.size();
  j["fit_setpoints"] = p.fit_setpoints;
  j["holdout_setpoints"] = p.holdout_setpoints;
  j["sensors"] = nlohmann::ordered_json::object();
  for (std::size_t k = 0; k < p.sensors.size(); ++k) {
    const analysis::SensorPrediction& s = p.sensors[k];
    nlohmann::ordered_json& o = j["sensors"][s.name];
    o["noise_sigma_uT"] = json_of(d.sensors[k].noise_sigma_uT);
    o["calibration"] = nlohmann::ordered_json::object();
    o["accuracy"] = nlohmann::ordered_json::object();
    for (const analysis::ModelPrediction& m : s.models) {
      const std::string name = to_string(m.model);
      nlohmann::ordered_json& c = o["calibration"][name];
      c["predicted_sigma_Kc"] = json_of(m.budget.sigma_total_Kc);
      c["predicted_sigma_bc"] = json_of(m.budget.sigma_total_bc);
      if (m.sigma_Kc_symmetric) {
        c["predicted_sigma_Kc_symmetric"] = json_of(*m.sigma_Kc_symmetric);
        c["predicted_sigma_bc_symmetric"] = json_of(*m.sigma_bc_symmetric);
      }
      const metrology::SourceFigures& total = m.budget.line("total").figures;
      c["predicted_sigma_offset_nT"] = json_of(total.offset_nT);
      c["predicted_sigma_scale_ppm"] = json_of(total.scale_ppm);
      c["predicted_sigma_angle_arcsec"] = total.angle_arcsec;
      nlohmann::ordered_json& b = c["predicted_budget"];
      for (const metrology::BudgetLine& l : m.budget.lines)
        b[l.source] = {{"offset_nT", json_of(l.figures.offset_nT)},
                       {"scale_ppm", json_of(l.figures.scale_ppm)},
                       {"angle_arcsec", l.figures.angle_arcsec}};
      o["accuracy"][name] = {{"vector_U95_uT", m.accuracy.vector_U95_uT},
                             {"magnitude_U95_uT", m.accuracy.magnitude_U95_uT},
                             {"angle_U95_deg", m.accuracy.angle_U95_deg},
                             {"basis", m.accuracy.basis}};
    }
    o["leverage"] = nlohmann::ordered_json::array();
    for (const analysis::StepLeverage& l : s.leverage) {
      nlohmann::ordered_json e;
      e["step"] = l.step + 1;
      e["kind"] = to_string(l.kind);
      e["setpoints"] = l.setpoints;
      e["fit_setpoints"] = l.fit_setpoints;
      e["time_s"] = l.time_s;
      for (const auto& [key, values] : {std::pair{"sigma_ratio_without", &l.sigma_ratio_without},
                                        std::pair{"sigma_ratio_halved", &l.sigma_ratio_halved},
                                        std::pair{"U95_ratio_without", &l.U95_ratio_without}})
        for (const auto& [model, r] : *values) e[key][to_string(model)] = ratio(r);
      o["leverage"].push_back(e);
    }
  }
  return j;
}

void print_table(const runner::RunPlan& plan, const analysis::Design& d, const analysis::DesignPrediction& p,
                 const std::string& noise_source) {
  const auto& sc = plan.scenario;
  fmt::print("Scenario  {} ({})\n", sc.name, sc.file.string());
  fmt::print("Cage      {}{}\n", plan.cage_path,
             d.cage && d.cage->uncertainty ? ", stated uncertainty: " + d.cage->uncertainty->source
                                           : " (no stated uncertainty: σ relative to the configured cage)");
  fmt::print("Noise     {}\n", noise_source);
  fmt::print("Plan      {} set points ({} fit, {} hold-out), {:.1f} min of settle and dwell (plus ramps and bus)\n\n",
             sc.setpoints.size(), p.fit_setpoints, p.holdout_setpoints, sc.planned_s() / 60);
  for (std::size_t k = 0; k < p.sensors.size(); ++k) {
    const analysis::SensorPrediction& s = p.sensors[k];
    fmt::print("{}: noise {:.1f} nT per sample and axis\n", s.name, 1e3 * d.sensors[k].noise_sigma_uT.mean());
    fmt::print("  {:<16} {:>22} {:>22} {:>10} {:>10}\n", "model", "σ offset nT (x y z)", "σ scale ppm (x y z)",
               "σ angle\"", "U95 µT");
    for (const analysis::ModelPrediction& m : s.models) {
      const metrology::SourceFigures& f = m.budget.line("total").figures;
      fmt::print("  {:<16} {:>6.1f} {:>7.1f} {:>7.1f} {:>6.0f} {:>7.0f} {:>7.0f} {:>10.1f} {:>10.3f}\n",
                 to_string(m.model), f.offset_nT.x(), f.offset_nT.y(), f.offset_nT.z(), f.scale_ppm.x(),
                 f.scale_ppm.y(), f.scale_ppm.z(), f.angle_arcsec, m.accuracy.vector_U95_uT);
      if (m.sigma_bc_symmetric)
        fmt::print("  {:<16} σ(bc) {:.1f} {:.1f} {:.1f} nT, σ(Kc diagonal) {:.0f} {:.0f} {:.0f} ppm\n",
                   "  symmetric gauge", 1e3 * m.sigma_bc_symmetric->x(), 1e3 * m.sigma_bc_symmetric->y(),
                   1e3 * m.sigma_bc_symmetric->z(), 1e6 * (*m.sigma_Kc_symmetric)(0, 0),
                   1e6 * (*m.sigma_Kc_symmetric)(1, 1), 1e6 * (*m.sigma_Kc_symmetric)(2, 2));
    }
    if (s.leverage.empty()) continue;
    fmt::print("  leverage: the largest σ ratio when a step's fit set points are left out, or every second one\n");
    for (const analysis::StepLeverage& l : s.leverage) {
      std::string ratios;
      for (const auto& [model, r] : l.sigma_ratio_without)
        ratios += fmt::format("  {} ×{} / ×{}", to_string(model), ratio_text(r),
                              ratio_text(l.sigma_ratio_halved.at(model)));
      fmt::print("  step {:>2} {:<16} {:>4} set points ({:>3} fit) {:>7.1f} s {}\n", l.step + 1, to_string(l.kind),
                 l.setpoints, l.fit_setpoints, l.time_s, l.fit_setpoints ? ratios : "  no fit set points: σ ×1");
    }
    fmt::print("\n");
  }
}

int run(const PlanOptions& o) {
  runner::RunRequest r;
  r.scenario_file = o.scenario;
  r.sim = true;  // the simulation configuration states each chip's noise; nothing is built or energised
  if (!o.cage.empty()) r.cage_file = o.cage;
  if (!o.sim_config.empty()) r.sim_config = o.sim_config;
  if (!o.sim_profile.empty()) r.sim_profile = o.sim_profile;
  const runner::RunPlan plan = runner::plan_new_run(r);
  runner::check_feasible(plan);
  const analysis::Design design = design_of(plan);
  const analysis::DesignPrediction prediction = analysis::predict_design(design, !o.no_leverage);
  const std::string noise_source =
      plan.sim_config.profile == "file"
          ? fmt::format("simulation configuration {}", plan.sim_config.file)
          : fmt::format("simulation profile {} ({})", plan.sim_config.profile, plan.sim_config.file);
  if (o.json)
    fmt::print("{}\n", to_json(plan, design, prediction, noise_source).dump(2));
  else
    print_table(plan, design, prediction, noise_source);
  return exit_code::ok;
}

}  // namespace

void add_plan_command(CLI::App& app, CommandRegistry& registry) {
  auto o = std::make_shared<PlanOptions>();
  CLI::App* cmd = app.add_subcommand(
      "plan",
      "Predict a campaign before energising anything: each model's σ of every calibration parameter (the "
      "design's Cramér–Rao bound with the sensors' stated noise and the cage's stated uncertainty), the U95 of "
      "a calibrated reading, the planned duration and what each step is worth (docs/planning.md)");
  cmd->add_option("SCENARIO", o->scenario, "scenario file (TOML; see scenarios/ and docs/file-formats.md)")
      ->required();
  cmd->add_option("--cage", o->cage, "FILE: cage configuration; overrides the scenario's [campaign] cage");
  cmd->add_option("--sim-config", o->sim_config,
                  "FILE: the simulation configuration whose [rm3100] and [mmc5983] state the chips' noise");
  cmd->add_option("--sim-profile", o->sim_profile,
                  "NAME: the compiled-in profile stating the chips' noise: ideal, realistic (default) or harsh")
      ->excludes("--sim-config");
  cmd->add_flag("--no-leverage", o->no_leverage, "skip the per-step leverage (a few predictions per fitting step)");
  cmd->add_flag("--json", o->json,
                "Print one JSON object (duration_s, setpoints, sensors.NAME.calibration.MODEL.predicted_sigma_Kc / "
                "predicted_sigma_bc (and _symmetric for known_magnitude), sensors.NAME.accuracy.MODEL.vector_U95_uT, "
                "sensors.NAME.leverage) instead of a table");
  cmd->footer(
      "Exit codes: 0 ok; 1 other failure; 2 bad usage, or a scenario, cage or simulation file refused (the "
      "message names the file, line and key), a set point outside the cage's limits, or a design whose fit set "
      "points do not determine a calibration.\n\n"
      "Examples:\n"
      "  harness plan scenarios/validation.toml\n"
      "  harness plan scenarios/smoke.toml --sim-profile ideal --json\n"
      "  harness plan scenarios/validation.toml --cage cage/examples/sim.toml --no-leverage");
  registry.add(cmd, [o] { return run(*o); });
}

}  // namespace hh::cli
