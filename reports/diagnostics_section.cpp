// SPDX-License-Identifier: MIT
#include "reports/diagnostics_section.hpp"

#include <cmath>

#include <fmt/format.h>

#include "common/html_escape.hpp"
#include "reports/report_ids.hpp"
#include "reports/svg_plot.hpp"

namespace hh::reports {
namespace {

using namespace analysis;

std::string v3(const Eigen::Vector3d& v, double scale, int precision) {
  return fmt::format("({:.{}f}, {:.{}f}, {:.{}f})", v.x() * scale, precision, v.y() * scale, precision, v.z() * scale,
                     precision);
}

std::string temperature_part(const TemperatureCoefficients& c) {
  std::string s = "<h3>Temperature coefficients</h3>";
  if (!c.estimated) {
    if (c.reason == "the samples carry no board temperature") return "";
    return s + "<p>Not estimated: " + html_escape(c.reason) + ".</p>";
  }
  s += fmt::format(
      "<p>The board temperature spans {:.2f} °C over the campaign (the channel's readings smoothed by a degree-{} "
      "polynomial in time); coefficients per sensor axis about T0 = {:.2f} °C, ±1σ.</p>",
      c.spread_C, c.smoothing_degree, c.reference_C);
  s += "<table><tr><th class=\"l\">Coefficient</th><th>Estimate</th><th>σ</th><th>Simulation truth</th></tr>";
  s += fmt::format(
      "<tr><td class=\"l\">scale (ppm/°C), {} sphere-sweep set points</td><td>{}</td><td>{}</td>"
      "<td>{}</td></tr>",
      c.n_samples, v3(c.scale_per_C, 1e6, 1), v3(c.scale_sigma_per_C, 1e6, 1),
      c.truth_scale_per_C ? v3(*c.truth_scale_per_C, 1e6, 1) : "—");
  if (c.offset_uT_per_C)
    s += fmt::format(
        "<tr><td class=\"l\">offset (nT/°C), {} ambient checks, against {}</td><td>{}</td><td>{}</td><td>{}{}</td>"
        "</tr>",
        c.n_checks, html_escape(c.offset_reference), v3(*c.offset_uT_per_C, 1e3, 1),
        v3(*c.offset_sigma_uT_per_C, 1e3, 1), c.truth_offset_uT_per_C ? v3(*c.truth_offset_uT_per_C, 1e3, 1) : "—",
        c.truth_chip_offset_uT_per_C ? " (chip alone " + v3(*c.truth_chip_offset_uT_per_C, 1e3, 1) + ")" : "");
  s += "</table>";
  if (c.offset_uT_per_C)
    s += "<p class=\"muted\">The offset coefficient is measured against the other sensor at the ambient checks: one "
         "sensor alone cannot tell its offset's drift from the lab field's; it is this sensor's coefficient minus "
         "the other's offset drift seen in this sensor's axes.</p>";
  return s;
}

std::string settle_part(const SettleCheck& c) {
  if (c.n_checked == 0) return "";
  std::string s = fmt::format(
      "<h3>Settle check</h3><p>First against last third of each dwell over {} set points (noise per sample {} µT; "
      "a set point fails beyond χ² = {:.1f}, a {:.0f} % campaign-wide false-alarm rate): ",
      c.n_checked, v3(c.noise_uT, 1, 4), c.threshold_chi2, 100 * c.false_alarm);
  s += fmt::format("<span class=\"{}\">{}</span>", c.pass() ? "pass" : "fail", c.pass() ? "pass" : "fail");
  if (c.transient_fraction)
    s += fmt::format("; transient after the commanded step {:.2e} ± {:.1e} of the step", *c.transient_fraction,
                     *c.transient_sigma);
  s += fmt::format("; {} set points fail on their own", c.failed.size());
  if (!c.failed.empty()) {
    s += " (";
    for (std::size_t i = 0; i < c.failed.size() && i < 20; ++i) s += (i ? ", " : "") + std::to_string(c.failed[i]);
    s += c.failed.size() > 20 ? ", …)" : ")";
  }
  return s + ".</p>";
}

std::string steps_part(const AmbientSteps& a) {
  if (a.n_checks < 4) return "";
  std::string s = fmt::format(
      "<h3>Ambient steps</h3><p>{} ambient checks (every sensor's, calibrated and averaged "
      "in the cage frame); a jump between consecutive checks beyond {:.0f}σ is a step. ",
      a.n_checks, a.threshold_sigma);
  s += fmt::format(
      "Consecutive checks scatter by ({:.3f}, {:.3f}, {:.3f}) µT (robust σ): a smaller step than about "
      "{:.2f} µT cannot be told from that scatter. ",
      a.sigma_uT.x(), a.sigma_uT.y(), a.sigma_uT.z(), a.threshold_sigma * a.sigma_uT.maxCoeff());
  if (a.steps.empty()) return s + "None found.</p>";
  s += fmt::format("{} found; the {} set points between their checks are marked (not excluded).</p>", a.steps.size(),
                   a.affected_setpoints.size());
  s += "<table><tr><th>Between checks (set points)</th><th>t (s)</th><th>Jump (µT, cage frame)</th><th>σ</th></tr>";
  for (const auto& x : a.steps)
    s += fmt::format("<tr><td>{} – {}</td><td>{:.0f} – {:.0f}</td><td>{}</td><td>{:.1f}</td></tr>", x.check_before,
                     x.check_after, x.t_before_s, x.t_after_s, v3(x.jump_uT, 1, 3), x.sigma_multiple);
  return s + "</table>";
}

std::string structure_part(const std::vector<ResidualStructure>& r) {
  if (r.empty()) return "";
  std::string s =
      "<h3>Residual structure</h3><table><tr><th class=\"l\">Step kind</th><th>Set points</th><th>RMS (µT)</th>"
      "<th>χ²/dof</th><th>p</th></tr>";
  for (const auto& x : r)
    s += fmt::format("<tr><td class=\"l\">{}</td><td>{}</td><td>{:.4f}</td><td>{:.2f}</td><td>{:.1e}</td></tr>",
                     to_string(x.step_kind), x.setpoints, x.rms_uT, x.chi2 / x.dof, x.p);
  return s + "</table>";
}

std::string truth_checks_part(const SensorAnalysis& a) {
  if (a.truth_checks.empty() || a.truth_checks.size() != a.checks.size()) return "";
  std::string s =
      "<h3>Checks with the simulation's true calibration</h3><p class=\"muted\">The ideal calibration of the "
      "simulated sensor scored on the same samples against the same thresholds: a check the estimate passes "
      "where the truth fails would pass only by fitting what the model cannot describe.</p><table><tr>"
      "<th class=\"l\">Check</th><th>Estimate</th><th>Truth</th><th>Threshold</th><th class=\"l\">Estimate / truth"
      "</th></tr>";
  for (std::size_t i = 0; i < a.checks.size(); ++i) {
    const Check& e = a.checks[i];
    const Check& t = a.truth_checks[i];
    s += fmt::format(
        "<tr><td class=\"l\">{}</td><td>{:.4g}</td><td>{:.4g}</td><td>{:.4g}</td><td class=\"l\">"
        "<span class=\"{}\">{}</span> / <span class=\"{}\">{}</span></td></tr>",
        html_escape(to_string(e.name)), e.value, t.value, e.threshold, e.pass ? "pass" : "fail",
        e.pass ? "pass" : "fail", t.pass ? "pass" : "fail", t.pass ? "pass" : "fail");
  }
  return s + "</table>";
}

}  // namespace

std::string diagnostics_section(const SensorAnalysis& a) {
  const SensorDiagnostics& d = a.diagnostics;
  std::string s = "<div id=\"" + section_id("diagnostics", a.name) + "\">";
  s += temperature_part(d.temperature) + settle_part(d.settle) + structure_part(d.residual_structure) +
       truth_checks_part(a);
  if (!d.warnings.empty()) {
    s += "<h3>What the model cannot describe</h3><ul>";
    for (const auto& w : d.warnings)
      s += "<li><b>" + std::string(to_string(w.kind)) + "</b>: " + html_escape(w.message) + "</li>";
    s += "</ul>";
  }
  return s + "</div>";
}

std::string run_diagnostics_section(const RunAnalysis& run) {
  std::string s = steps_part(run.diagnostics.ambient_steps);
  const auto& d = run.diagnostics.sensors_difference;
  if (!d) return s;
  s += fmt::format(
      "<p>The two sensors' calibrated fields on {} hold-out set points: {} − {} RMS {:.4f} µT, mean {} µT, "
      "χ²/dof {:.2f} (p = {:.1e}) against their noise{}.</p>",
      d->setpoints, html_escape(d->sensor_a), html_escape(d->sensor_b), d->rms_uT, v3(d->mean_difference_uT, 1, 4),
      d->chi2 / d->dof, d->p, run.diagnostics.warnings.empty() ? "" : ": beyond it (see the warnings)");
  return s;
}

}  // namespace hh::reports
