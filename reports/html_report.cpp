// SPDX-License-Identifier: MIT
#include "reports/html_report.hpp"

#include <cmath>
#include <map>
#include <set>

#include <fmt/format.h>

#include "analysis/analyse.hpp"
#include "common/html_escape.hpp"
#include "reports/diagnostics_section.hpp"
#include "reports/events_section.hpp"
#include "reports/html_tables.hpp"
#include "reports/identity_section.hpp"
#include "reports/report_ids.hpp"
#include "reports/sphere_view.hpp"
#include "reports/svg_plot.hpp"
#include "reports/uncertainty_section.hpp"
#include "reports/verdict_banner.hpp"

namespace hh::reports {
namespace {

using namespace analysis;
namespace key = store::meta_key;

const char* kStyle = R"css(
body{font-family:system-ui,-apple-system,"Segoe UI",sans-serif;margin:2em auto;max-width:1150px;padding:0 1em;color:#222;line-height:1.35}
h1{font-size:1.6em;margin-bottom:.2em} h2{border-bottom:2px solid #0072B2;padding-bottom:.15em;margin-top:1.6em}
h3{margin-top:1.2em} table{border-collapse:collapse;margin:.5em 0;font-size:.9em}
td,th{border:1px solid #ccc;padding:.25em .5em;text-align:right;vertical-align:top} th{background:#eef2f8}
td.l,th.l{text-align:left} .pass{color:#006d3a;font-weight:bold} .fail{color:#b00020;font-weight:bold}
.incomplete{color:#8a5a00;font-weight:bold} .muted{color:#666} .mono{font-family:ui-monospace,monospace;font-size:.85em}
.plots{display:flex;flex-direction:column;gap:.8em;overflow-x:auto} .figure{margin:1em 0;overflow-x:auto}
.wide{overflow-x:auto;max-width:100%} svg{max-width:none;background:#fff}
pre{background:#f6f6f6;padding:.6em;overflow-x:auto;font-size:.8em}
table.m{margin:0;font-family:ui-monospace,monospace;font-size:.85em} table.m td{border:none;padding:0 .4em;white-space:nowrap}
.banner{border:3px solid #888;border-radius:6px;padding:.2em 1em .6em;margin:1em 0}
.banner.pass{border-color:#009E73;color:inherit;font-weight:normal} .banner.fail{border-color:#D55E00;color:inherit;font-weight:normal}
.banner.incomplete{border-color:#E69F00;color:inherit;font-weight:normal} .banner h2{border:none;margin-top:.4em}
.banner ul{margin:0;padding-left:1.2em} tr.sev-error td{background:#fde8e0}
.viewer{display:flex;flex-wrap:wrap;gap:1em;align-items:flex-start} canvas.sphere3d{border:1px solid #ccc;cursor:grab;touch-action:none;max-width:100%;height:auto}
.viewer-legend{display:flex;flex-direction:column;gap:.4em;font-size:.9em}
.key{display:inline-block;width:10px;height:10px;border-radius:50%;vertical-align:middle} .key.line{width:16px;height:0;border-top:2px solid;border-radius:0}
.print-only{display:none}
@media print{
 body{margin:0;max-width:none;padding:0;font-size:10pt}
 h1,h2,h3,h4,summary{break-after:avoid;page-break-after:avoid}
 h2+*,h3+*,h4+*{break-before:avoid;page-break-before:avoid}
 section.sensor{break-before:page;page-break-before:always}
 thead{display:table-header-group} tr,svg,canvas,.figure>p,.banner,.keep{break-inside:avoid;page-break-inside:avoid}
 .wide,.figure,.plots{overflow:visible} pre{white-space:pre-wrap;overflow:visible} svg,canvas{max-width:100%;height:auto}
 details{display:none} .print-only{display:block}
 .viewer-legend input,.viewer-legend button{display:none}
}
)css";

std::string num(double v, int precision = 4) {
  if (!std::isfinite(v)) return "—";
  return fmt::format("{:.{}f}", v, precision);
}

const char* verdict_class(Verdict v) { return v == Verdict::pass ? "pass" : v == Verdict::fail ? "fail" : "muted"; }

std::string label(Verdict v) { return to_string(v); }
std::string label(Model k) { return to_string(k); }

// A matrix or vector with its 1σ, as a small borderless table so that the columns line up.
std::string matrix_cell(const Eigen::Matrix3d& m, const Eigen::Matrix3d& s) {
  std::string out = "<table class=\"m\">";
  for (int r = 0; r < 3; ++r) {
    out += "<tr>";
    for (int c = 0; c < 3; ++c)
      out += fmt::format("<td>{:.6f}<span class=\"muted\"> ±{:.1e}</span></td>", m(r, c), s(r, c));
    out += "</tr>";
  }
  return out + "</table>";
}

std::string vector_cell(const Eigen::Vector3d& v, const Eigen::Vector3d& s) {
  std::string out = "<table class=\"m\">";
  for (int i = 0; i < 3; ++i)
    out += fmt::format("<tr><td>{:.4f}<span class=\"muted\"> ±{:.1e}</span></td></tr>", v[i], s[i]);
  return out + "</table>";
}

std::string provenance(const RunAnalysis& run) {
  std::string s = "<section id=\"provenance\"><h2>Provenance</h2><table>";
  const RunRecord& record = run.record;
  const std::pair<std::string_view, const char*> rows[] = {{key::scenario_name, "Scenario"},
                                                           {key::scenario_path, "Scenario file"},
                                                           {key::scenario_sha256, "Scenario SHA-256"},
                                                           {key::cage_path, "Cage file"},
                                                           {key::cage_sha256, "Cage SHA-256"},
                                                           {key::mode, "Mode"},
                                                           {key::seed, "Seed"},
                                                           {key::sim_profile, "Simulation profile"},
                                                           {key::sim_profile_sha256, "Simulation profile SHA-256"},
                                                           {key::sim_config_sha256, "Simulation config SHA-256"},
                                                           {key::software_version, "Software"},
                                                           {key::git_revision, "Git revision"},
                                                           {key::magnetic_model, "Magnetic model"},
                                                           {key::magnetic_model_epoch, "Model epoch"},
                                                           {key::started_utc, "Started (UTC)"},
                                                           {key::ended_utc, "Ended (UTC)"},
                                                           {key::status, "Status"},
                                                           {key::setpoints_planned, "Set points planned"}};
  for (const auto& [k, label] : rows) {
    const auto value = record.meta_value(k);
    s += fmt::format("<tr><th class=\"l\">{}</th><td class=\"l mono\">{}</td></tr>", label,
                     value ? html_escape(*value) : "—");
  }
  s += fmt::format("<tr><th class=\"l\">Set points committed</th><td class=\"l\">{}</td></tr></table>",
                   record.setpoints.size());
  s += supplies_table(record);
  // Collapsed on screen, printed in full: a closed <details> prints as its summary alone, so print shows a
  // copy instead.
  const auto collapsed = [&s](const std::string& title, const std::string& text) {
    s += "<details><summary>" + title + "</summary><pre>" + html_escape(text) + "</pre></details>";
    s += "<div class=\"print-only\"><h3>" + title + "</h3><pre>" + html_escape(text) + "</pre></div>";
  };
  if (const auto text = record.meta_value(key::scenario_text)) collapsed("Scenario file as run", *text);
  if (const auto text = record.meta_value(key::cage_text)) collapsed("Cage configuration as run", *text);
  return s + "</section>";
}

// The run's warnings. A sensor's model warnings (linearity, residual structure per step kind, ...) are in full
// under that sensor ("What the model cannot describe", with the residual table); here a kind that recurs is one
// line per sensor, with a link, so that the other warnings are not lost among them (the realistic simulation
// gives five residual-structure warnings per sensor).
std::string summary_warnings(const RunAnalysis& run) {
  if (run.warnings.empty()) return "";
  std::map<std::pair<std::string, std::string>, int> per_kind;  // (sensor, kind) → count, in name order
  for (const auto& a : run.sensors)
    for (const auto& w : a.diagnostics.warnings) ++per_kind[{a.name, to_string(w.kind)}];
  std::set<std::string> collapsed;  // the lines counted below instead
  for (const auto& a : run.sensors)
    for (const auto& w : a.diagnostics.warnings)
      if (per_kind[{a.name, to_string(w.kind)}] > 1)
        collapsed.insert(a.name + ": " + to_string(w.kind) + ": " + w.message);
  std::string s = "<h3>Warnings</h3><ul>";
  for (const auto& w : run.warnings)
    if (!collapsed.count(w)) s += "<li>" + html_escape(w) + "</li>";
  for (const auto& [key, count] : per_kind)
    if (count > 1)
      s += fmt::format(
          "<li>{}: {} in {} parts of the campaign: what the calibration model does not describe, each in full <a "
          "href=\"#{}\">under the sensor</a></li>",
          html_escape(key.first), html_escape(key.second), count, section_id("diagnostics", key.first));
  return s + "</ul>";
}

std::string summary(const RunAnalysis& run) {
  std::string s =
      fmt::format("<section id=\"summary\"><h2>Summary</h2><p>Run verdict: <span class=\"{}\">{}</span></p>",
                  verdict_class(run.verdict), html_escape(label(run.verdict)));
  s += "<table><tr><th class=\"l\">Sensor</th><th>Fit samples</th><th>Hold-out samples</th><th>Flagged</th>"
       "<th>Vector RMS (µT)</th><th>|B| RMS (µT)</th><th>Angle RMS (°)</th><th class=\"l\">Verdict</th></tr>";
  for (const auto& a : run.sensors) {
    const ModelCalibration* v = a.model(Model::vector);
    const bool ok = v && v->ok && v->scores.vector_uT.n;
    s += fmt::format(
        "<tr><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
        "<td class=\"l {}\">{}</td></tr>",
        html_escape(a.name), a.n_fit, a.n_holdout, a.flagged.total, ok ? num(v->scores.vector_uT.rms) : "—",
        ok ? num(v->scores.magnitude_uT.rms) : "—", ok ? num(v->scores.angle_deg.rms) : "—", verdict_class(a.verdict),
        html_escape(label(a.verdict)));
  }
  s += "</table>";
  for (const auto& a : run.sensors) {
    const ModelCalibration* m = a.model(a.scores_model);
    if (m && m->accuracy)
      s += fmt::format("<p>{} ({}): a calibrated reading is good to {} µT (vector, k = 2). {}</p>",
                       html_escape(a.name), html_escape(label(m->kind)), num(m->accuracy->vector_U95_uT, 3),
                       html_escape(a.verdict_basis));
  }
  if (run.sensors_compared_uT)
    s += fmt::format(
        "<p>The two sensors compared on the hold-out set points (vector calibrations, dwell means): "
        "|h₁ − h₂| RMS {} µT, p95 {} µT, max {} µT over {} set points.</p>",
        num(run.sensors_compared_uT->rms), num(run.sensors_compared_uT->p95), num(run.sensors_compared_uT->max),
        run.sensors_compared_uT->n);
  s += run_diagnostics_section(run);
  s += summary_warnings(run);
  return s + "</section>";
}

std::string model_tables(const SensorAnalysis& a) {
  std::string s =
      "<h3>Calibrations (fitted on the sphere-sweep fit points)</h3><p class=\"muted\">h = Kc·raw + bc. "
      "diagonal is the diagonal ellipsoid method of Hu et al. 2019, as used by UNLP for USAT-1; full adds cross "
      "terms; known_magnitude holds H0 at the "
      "commanded |B|; vector fits raw = K·B_cmd + b against the commanded vectors. ± are 1σ.</p>"
      "<table><tr><th class=\"l\">Model</th><th class=\"l\">Kc</th><th class=\"l\">bc (µT)</th><th>H0 (µT)</th>"
      "<th>Coverage</th><th>Fit residual RMS (µT)</th><th class=\"l\">Notes</th></tr>";
  for (const auto& m : a.models) {
    if (!m.ok) {
      s += fmt::format("<tr><td class=\"l\">{}</td><td class=\"l\" colspan=\"6\">refused: {}</td></tr>",
                       html_escape(label(m.kind)), html_escape(m.refusal));
      continue;
    }
    std::string notes;
    if (m.vector)
      notes = fmt::format("mounting rotation {}° (±{}°)", num(m.vector->rotation_angle_deg, 3),
                          num(m.vector->sigma_rotation_vector_deg.norm(), 3));
    else
      notes = fmt::format("predicted σ offsets ({}, {}, {}) nT, scales ({}, {}, {}) ppm",
                          num(m.predicted_sigma_offset_nT.x(), 1), num(m.predicted_sigma_offset_nT.y(), 1),
                          num(m.predicted_sigma_offset_nT.z(), 1), num(m.predicted_sigma_scale_ppm.x(), 0),
                          num(m.predicted_sigma_scale_ppm.y(), 0), num(m.predicted_sigma_scale_ppm.z(), 0));
    s += fmt::format(
        "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td class=\"l\">{}</td><td>{}</td><td>{}</td>"
        "<td>{}</td><td class=\"l\">{}</td></tr>",
        html_escape(label(m.kind)), matrix_cell(m.Kc, m.sigma_Kc), vector_cell(m.bc, m.sigma_bc), num(m.H0),
        num(m.coverage), num(m.residual_rms_uT, 5), html_escape(notes));
  }
  s += "</table>";

  s += "<h3>Scores on the hold-out set points (never used in a fit)</h3><table><tr><th class=\"l\">Model</th>"
       "<th>|B| RMS</th><th>|B| p95</th><th>|B| max</th><th>vector RMS</th><th>vector p95</th><th>vector max</th>"
       "<th>angle RMS (°)</th><th>angle p95</th><th>angle max</th></tr>";
  for (const auto& m : a.models) {
    if (!m.ok || !m.scores.magnitude_uT.n) continue;
    const auto& c = m.scores;
    s += fmt::format(
        "<tr><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
        "<td>{}</td><td>{}</td><td>{}</td></tr>",
        html_escape(label(m.kind)), num(c.magnitude_uT.rms), num(c.magnitude_uT.p95), num(c.magnitude_uT.max),
        num(c.vector_uT.rms), num(c.vector_uT.p95), num(c.vector_uT.max), num(c.angle_deg.rms, 3),
        num(c.angle_deg.p95, 3), num(c.angle_deg.max, 3));
  }
  s += "</table><p class=\"muted\">µT unless stated. Scalar models are aligned to the cage frame by the rotation "
       "that best maps their fit-point output onto the commanded fields; vector is scored directly. diagonal and "
       "full know the shape but not the absolute scale, which shows in their |B| errors.</p>";

  if (a.truth && a.truth->noise_uT) {
    const double noise = *a.truth->noise_uT;
    s += fmt::format(
        "<h3>Against the simulator's truth</h3><p>Simulated per-sample noise {} µT per axis (chip noise "
        "and quantisation).{}</p><table><tr><th class=\"l\">Model</th><th>scale error (ppm)</th>"
        "<th>offset error (nT)</th><th>rotation error (°)</th><th>chip alone: scale (ppm)</th>"
        "<th>chip alone: offset (nT)</th><th>hold-out |B| RMS / noise</th><th>vector RMS / (√3·noise)</th></tr>",
        num(noise, 5),
        a.truth->cage_scale_error_ppm
            ? fmt::format(" The configured cage differs from the simulated one by {} ppm in scale and {} nT "
                          "in ambient: a calibration against commanded fields inherits that (harness "
                          "characterize measures it).",
                          num(*a.truth->cage_scale_error_ppm, 0), num(a.truth->cage_offset_error_nT.value_or(NAN), 1))
            : std::string());
    for (const auto& m : a.models) {
      if (!m.ok || !m.truth) continue;
      const TruthErrors& e = *m.truth;
      s += fmt::format(
          "<tr><td "
          "class=\"l\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
          html_escape(label(m.kind)), num(e.scale_error_ppm, 0), num(e.offset_error_nT, 1),
          e.rotation_error_deg ? num(*e.rotation_error_deg, 4) : "—", num(e.chip_scale_error_ppm, 0),
          num(e.chip_offset_error_nT, 1), num(m.scores.magnitude_uT.rms / noise, 3),
          num(m.scores.vector_uT.rms / (std::sqrt(3.0) * noise), 3));
    }
    s += "</table><p class=\"muted\">Against the sensor as the commanded fields see it (chip and configured cage). "
         "Scale error: max |σᵢ(Kc·K_true) − 1| for models with absolute scale, else the spread of σᵢ. Offset error: "
         "|estimated hard-iron centre − true|. Isotropic noise of σ per axis gives a |B| error of σ RMS and a vector "
         "error of √3·σ RMS: both ratios are 1 when a calibration leaves nothing but the noise.</p>";
  }

  if (!a.checks.empty()) {
    s += "<h3>Checks</h3><table><tr><th class=\"l\">Check</th><th "
         "class=\"l\">Model</th><th>Value</th><th>Threshold</th>"
         "<th class=\"l\">Result</th></tr>";
    for (const auto& c : a.checks)
      s += fmt::format(
          "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td>{}</td><td>{} {}</td><td class=\"l "
          "{}\">{}</td></tr>",
          html_escape(to_string(c.name)), html_escape(label(c.model)), num(c.value, 5), c.lower_is_better ? "≤" : "≥",
          num(c.threshold, 5), c.pass ? "pass" : "fail", c.pass ? "pass" : "fail");
    s += "</table>";
    for (const auto& c : a.checks)
      if (!c.pass && !c.detail.empty()) s += "<p class=\"fail\">" + html_escape(c.detail) + ".</p>";
  }
  s += fmt::format("<p>Verdict for {}: <span class=\"{}\">{}</span></p>", html_escape(a.name),
                   verdict_class(a.verdict), html_escape(label(a.verdict)));
  return s;
}

// The scalar reference's judgement of the cage, and each sensor's |B| against it.
std::string cage_consistency_section(const RunAnalysis& run) {
  if (!run.reference) return "";
  const ReferenceAnalysis& r = *run.reference;
  std::string s = fmt::format(
      "<section id=\"cage-consistency\"><h2>Cage against the scalar reference</h2><p>{} ({}): {} set points, "
      "stated σ {} nT per reading{}. Commanded |B| of the configured cage minus the reference: RMS {} nT, mean {} "
      "nT, max {} nT.</p>",
      html_escape(r.instrument), html_escape(r.connection), r.setpoints, num(1e3 * r.stated_sigma_uT, 3),
      r.scale_sigma > 0 ? fmt::format(", own calibration {} ppm", num(1e6 * r.scale_sigma, 1)) : std::string(),
      num(1e3 * r.commanded_minus_reference_uT.rms, 1), num(1e3 * r.commanded_minus_reference_uT.mean, 1),
      num(1e3 * r.commanded_minus_reference_uT.max, 1));
  if (const auto& k = r.consistency) {
    s += fmt::format(
        "<p>Cage {}: <span class=\"{}\">{}</span> (χ² = {} for {} degrees of freedom, p = {:.3g}; "
        "consistent when p ≥ {}).</p>",
        html_escape(r.cage_name), k->consistent ? "pass" : "fail", k->consistent ? "consistent" : "inconsistent",
        num(k->chi2, 2), k->dof, k->chi2_p, num(k->alpha, 3));
    s += "<table><tr><th class=\"l\"></th><th>x</th><th>y</th><th>z</th></tr><tr><td class=\"l\">coil constant "
         "error (ppm)</td>";
    for (int i = 0; i < 3; ++i)
      s += fmt::format("<td>{} ± {}</td>", num(k->coil_constant_error_ppm(i), 0),
                       num(k->coil_constant_sigma_ppm(i), 0));
    s += "</tr><tr><th class=\"l\"></th><th>(x, y)</th><th>(x, z)</th><th>(y, z)</th></tr><tr><td "
         "class=\"l\">orthogonality error (arcsec)</td>";
    for (int i = 0; i < 3; ++i)
      s += fmt::format("<td>{} ± {}</td>", num(k->orthogonality_error_arcsec(i), 1),
                       num(k->orthogonality_sigma_arcsec(i), 1));
    s += fmt::format(
        "</tr></table><p class=\"muted\">Implied by the reference's |B| (coil model |B|² = IᵀCᵀCI + 2IᵀCᵀA + |A|², "
        "weighted least squares over {} set points; |B| residual {} nT RMS, χ²/dof {}) minus the configured cage; "
        "± the combined 1σ of the fit and the cage's stated uncertainty. Basis: {}.</p>",
        k->setpoints, num(k->fit_residual_rms_nT, 2), num(k->fit_chi2_per_dof, 2), html_escape(k->basis));
  } else {
    s += "<p class=\"fail\">The cage could not be checked: " + html_escape(r.consistency_refusal) + "</p>";
  }
  std::string rows;
  for (const auto& a : run.sensors)
    if (a.reference_magnitude_uT)
      rows += fmt::format(
          "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
          html_escape(a.name), html_escape(label(a.scores_model)), a.reference_magnitude_uT->n,
          num(1e3 * a.reference_magnitude_uT->rms, 1), num(1e3 * a.reference_magnitude_uT->mean, 1),
          num(1e3 * a.reference_magnitude_uT->max, 1));
  if (!rows.empty())
    s += "<table><tr><th class=\"l\">Sensor</th><th class=\"l\">Model</th><th>set points</th><th>calibrated |B| − "
         "reference: RMS (nT)</th><th>mean (nT)</th><th>max (nT)</th></tr>" +
         rows + "</table>";
  return s + "</section>";
}

std::optional<double> threshold_of(const SensorAnalysis& a, CheckName name) {
  for (const auto& c : a.checks)
    if (c.name == name) return c.threshold;
  return std::nullopt;
}

// The limit as a threshold line, labelled with the scenario's key.
void add_limit(std::vector<HLine>& lines, const SensorAnalysis& a, CheckName name, double scale = 1,
               bool both_signs = false) {
  if (const auto t = threshold_of(a, name)) {
    lines.push_back({scale * *t, fmt::format("{} = {:g}", to_string(name), *t), palette::black});
    if (both_signs) lines.push_back({-scale * *t, fmt::format("−{}", to_string(name)), palette::black});
  }
}

// The zero-field offset per axis with its 1σ, against the scenario's limit (on the largest axis).
std::string zero_field_plot(const SensorAnalysis& a) {
  if (!a.zero_field) return "";
  const char* names[3] = {"x", "y", "z"};
  std::vector<Series> series;
  for (int k = 0; k < 3; ++k)
    series.push_back({fmt::format("{} offset ±1σ", names[k]),
                      palette::axis[k],
                      {{k + 1.0, a.zero_field->offset_nT[k]}},
                      false,
                      false,
                      {a.zero_field->sigma_nT[k]},
                      4.0});
  PlotOptions o;
  o.title = fmt::format("Zero-field step ({} null step(s), {}): offset per axis", a.zero_field->steps,
                        to_string(a.scores_model));
  o.x_label = "axis";
  o.x_ticks = {{1, "x"}, {2, "y"}, {3, "z"}};
  o.y_label = "calibrated − commanded (nT)";
  o.height = 300;
  add_limit(o.hlines, a, CheckName::zero_field_offset_uT, 1e3, true);
  return "<div class=\"figure keep\">" + svg_plot(series, {}, o) + "</div>";
}

std::string plots(const SensorAnalysis& a, const RunRecord& record) {
  std::string s = "<div class=\"figure\"><h3>Plots</h3><div class=\"plots\">";
  const ModelCalibration* full = a.model(Model::full);
  const ModelCalibration* vec = a.model(Model::vector);
  const ModelCalibration* cal = vec && vec->ok ? vec : (full && full->ok ? full : nullptr);
  // Raw and calibrated sphere-sweep samples (fit and hold-out) in the three projections, with the circle of
  // radius H0; at most ~1500 points each so the file stays small.
  std::vector<const store::SampleRecord*> samples;
  if (const auto all = record.samples.find(a.name); all != record.samples.end())
    for (const auto& x : all->second)
      if (const auto* p = record.setpoint(x.setpoint);
          p && (p->role == store::SetpointRole::fit || p->role == store::SetpointRole::holdout))
        samples.push_back(&x);
  const std::size_t stride = std::max<std::size_t>(1, samples.size() / 1500);
  const char* names[3] = {"x", "y", "z"};
  const int pairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};
  for (const auto& pr : pairs) {
    Series raw{"raw", palette::vermillion, {}, false}, calibrated{"calibrated", palette::blue, {}, false};
    raw.marker_radius = calibrated.marker_radius = 1.5;
    for (std::size_t i = 0; i < samples.size(); i += stride) {
      if (samples[i]->flags) continue;
      const Eigen::Vector3d& r = samples[i]->field_uT;
      raw.points.emplace_back(r[pr[0]], r[pr[1]]);
      if (cal) {
        const Eigen::Vector3d h = cal->Kc * r + cal->bc;
        calibrated.points.emplace_back(h[pr[0]], h[pr[1]]);
      }
    }
    std::vector<Circle> circles;
    if (cal) circles.push_back({0, 0, cal->H0, palette::black});
    s += svg_plot({raw, calibrated}, circles,
                  {fmt::format("{}: {}{} projection (circle: |B| = H0)", a.name, names[pr[0]], names[pr[1]]),
                   fmt::format("{} (µT)", names[pr[0]]), fmt::format("{} (µT)", names[pr[1]]), 640, 460, true});
  }
  if (!a.magnitude_residuals_uT.empty()) {
    PlotOptions o{"|B| residual on hold-out samples", "|h| − |B_cmd| (µT)", "samples", 640, 300, false};
    if (const auto t = threshold_of(a, CheckName::magnitude_p95_uT)) {
      o.vlines.push_back({*t, fmt::format("magnitude_p95_uT = {:g}", *t), palette::black});
      o.vlines.push_back({-*t, "", palette::black});
    }
    s += svg_histogram(a.magnitude_residuals_uT, 40, o, palette::sky_blue);
  }
  if (!a.residual_per_setpoint.empty()) {
    Series r{"hold-out set point", palette::blue, {}, false};
    r.marker_radius = 2.5;
    for (const auto& [i, e] : a.residual_per_setpoint) r.points.emplace_back(i, e);
    PlotOptions o{"Residual per hold-out set point (vector model, dwell mean)",
                  "set point",
                  "|h − B_cmd| (µT)",
                  640,
                  300,
                  false};
    add_limit(o.hlines, a, CheckName::vector_p95_uT);
    add_limit(o.hlines, a, CheckName::vector_rms_uT);
    s += svg_plot({r}, {}, o);
  }
  if (!a.orbit.empty()) {
    // One plot per axis: measured as markers in the axis's colour, the commanded line drawn over them (it would
    // vanish under the markers otherwise, the two agreeing to a fraction of a µT); then what the eye cannot
    // see at that scale, measured − commanded.
    std::vector<Series> differences;
    for (int k = 0; k < 3; ++k) {
      Series c{"commanded", palette::black, {}, true};
      Series m{"measured (dwell mean)", palette::axis[k], {}, false};
      Series d{fmt::format("{}: measured − commanded", names[k]), palette::axis[k], {}, false};
      m.marker_radius = 3;
      d.marker_radius = 2.5;
      for (const auto& o : a.orbit) {
        c.points.emplace_back(o.t_s, o.commanded_uT[k]);
        m.points.emplace_back(o.t_s, o.measured_uT[k]);
        d.points.emplace_back(o.t_s, o.measured_uT[k] - o.commanded_uT[k]);
      }
      differences.push_back(std::move(d));
      s += svg_plot({m, c}, {},
                    {fmt::format("Orbit replay, {} axis: commanded (line) and measured (markers)", names[k]),
                     "orbit time (s)", fmt::format("B{} (µT)", names[k]), 720, 240, false});
    }
    s += svg_plot(differences, {},
                  {"Orbit replay: measured − commanded per axis", "orbit time (s)", "error (µT)", 720, 280, false});
  }
  if (a.drift.ambient_track.size() >= 2) {
    std::vector<Series> series;
    const Eigen::Vector3d first = a.drift.ambient_track.front().second;
    Series norm{"|Δ|", palette::black, {}, true};
    for (int k = 0; k < 3; ++k) {
      Series d{fmt::format("Δ{}", names[k]), palette::axis[k], {}, true};
      d.dashed = k == 1;
      for (const auto& [t, h] : a.drift.ambient_track) d.points.emplace_back(t, h[k] - first[k]);
      series.push_back(d);
    }
    for (const auto& [t, h] : a.drift.ambient_track) norm.points.emplace_back(t, (h - first).norm());
    series.push_back(norm);
    PlotOptions o{
        "Drift at the ambient checks (coils off)", "run time (s)", "field − first check (µT)", 640, 300, false};
    add_limit(o.hlines, a, CheckName::drift_max_uT);
    s += svg_plot(series, {}, o);
  }
  return s + "</div></div>";
}
}  // namespace

std::string html_report(const analysis::RunAnalysis& run) {
  const std::string name = run.record.meta_value(key::scenario_name).value_or("run");
  std::string s =
      "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><meta name=\"viewport\" "
      "content=\"width=device-width, initial-scale=1\"><title>Validation report: " +
      html_escape(name) + "</title><style>" + kStyle + "</style></head><body>";
  s += "<h1>Magnetometer validation report: " + html_escape(name) + "</h1>";
  s += fmt::format("<p class=\"muted\">Helmholtz-cage validation harness. Run directory {}.</p>",
                   html_escape(run.record.dir.string()));
  s += verdict_banner(run);
  s += provenance(run);
  s += summary(run);
  s += cage_consistency_section(run);
  for (const auto& a : run.sensors) {
    s += "<section id=\"" + section_id("sensor", a.name) + "\" class=\"sensor\"><h2>Sensor " + html_escape(a.name) +
         "</h2>";
    s += "<h3>Identity and settings</h3>" + sensor_identity_table(run.record, a.name);
    s += fmt::format("<p>{} samples ({} flagged and excluded{}); {} fit samples, {} hold-out samples.</p>",
                     a.n_samples, a.flagged.total, a.flagged.total ? ": " + flag_kinds(a.flagged) : "", a.n_fit,
                     a.n_holdout);
    s += "<div id=\"" + section_id("calibrations", a.name) + "\">" + model_tables(a) + "</div>";
    const DriftAnalysis& d = a.drift;
    if (d.checks_agree_p && d.correction_degree > 0)
      s += fmt::format(
          "<p>The ambient checks differ by more than their own noise (χ² p = {:.2g}): the drift, a "
          "degree-{} polynomial in time through the {} checks, was removed from every sample before "
          "fitting and scoring (largest correction {} µT).</p>",
          *d.checks_agree_p, d.correction_degree, d.ambient_track.size(), num(d.correction_max_uT));
    else if (d.checks_agree_p)
      s += fmt::format("<p>The ambient checks agree within their noise (χ² p = {:.2g}): no drift correction.</p>",
                       *d.checks_agree_p);
    if (d.max_uT)
      s += fmt::format("<p>Drift at {} ambient checks: max {} µT from the first{}.</p>", d.ambient_track.size(),
                       num(*d.max_uT),
                       d.rate_uT_per_h ? fmt::format(", rate ({}, {}, {}) µT/h", num(d.rate_uT_per_h->x()),
                                                     num(d.rate_uT_per_h->y()), num(d.rate_uT_per_h->z()))
                                       : std::string());
    if (a.orbit_error_uT)
      s += fmt::format("<p>Orbit replay over {} set points: |measured − commanded| RMS {} µT, max {} µT.</p>",
                       a.orbit.size(), num(a.orbit_error_uT->rms), num(a.orbit_error_uT->max));
    s += uncertainty_section(a, run);
    s += zero_field_plot(a);
    s += sphere3d_section(a, run.record);
    s += direction_error_section(a, run.record);
    s += diagnostics_section(a);
    s += plots(a, run.record);
    s += "</section>";
  }
  s += events_section(run.record.events);
  s += sphere_viewer_script();
  return finish_tables(s) + "</body></html>\n";
}

}  // namespace hh::reports
