// SPDX-License-Identifier: MIT
#include "reports/verdict_banner.hpp"

#include <cmath>

#include <fmt/format.h>

#include "common/html_escape.hpp"
#include "reports/report_ids.hpp"
#include "reports/svg_plot.hpp"

namespace hh::reports {
namespace {

std::string g(double v) { return std::isfinite(v) ? fmt::format("{:.4g}", v) : "not computed"; }

// The style of a verdict: pass green, fail red, incomplete amber; no thresholds neutral (nothing was judged, and a
// complete run is not an incomplete one).
const char* css_class(Verdict verdict) {
  switch (verdict) {
    case Verdict::pass:
      return "pass";
    case Verdict::fail:
      return "fail";
    case Verdict::incomplete:
      return "incomplete";
    case Verdict::no_thresholds:
      return "no-thresholds";
  }
  return "incomplete";  // unreachable: the switch names every verdict
}

}  // namespace

double check_margin(const analysis::Check& c) {
  if (!std::isfinite(c.value)) return std::numeric_limits<double>::quiet_NaN();
  return c.lower_is_better ? c.threshold - c.value : c.value - c.threshold;
}

double check_margin_relative(const analysis::Check& c) {
  const double m = check_margin(c);
  if (!std::isfinite(m) || c.threshold == 0) return std::numeric_limits<double>::quiet_NaN();
  return m / std::abs(c.threshold);
}

Verdict banner_verdict(const analysis::SensorAnalysis& a, std::optional<store::RunStatus> status) {
  return status == store::RunStatus::complete ? a.verdict : Verdict::incomplete;
}

std::string verdict_banner(const analysis::RunAnalysis& run) {
  const auto status = run.record.status();
  std::string s = fmt::format("<section id=\"verdict\" class=\"banner {}\"><h2>Verdict: {}</h2>",
                              css_class(run.verdict), html_escape(to_string(run.verdict)));
  if (status != store::RunStatus::complete)
    s += fmt::format(
        "<p>The run is {} ({} of {} set points committed): no sensor is passed on part of a "
        "campaign. Resume it with <span class=\"mono\">harness run --resume</span>.</p>",
        html_escape(run.record.meta_value(store::meta_key::status).value_or("without a status")),
        run.record.setpoints.size(),
        html_escape(run.record.meta_value(store::meta_key::setpoints_planned).value_or("?")));
  s += "<div class=\"wide\"><table><thead><tr><th class=\"l\">Sensor</th><th class=\"l\">Verdict</th><th "
       "class=\"l\">Model judged</th><th class=\"l\">Failing checks: value, threshold, margin</th><th "
       "class=\"l\">Accuracy claim and its basis</th></tr></thead><tbody>";
  for (const auto& a : run.sensors) {
    const Verdict v = banner_verdict(a, status);
    std::string failing;
    for (const auto& c : a.checks) {
      if (c.pass) continue;
      const double m = check_margin(c), rel = check_margin_relative(c);
      failing += fmt::format(
          "<li><span class=\"mono\">{}</span>: {} against {} {}{}</li>", html_escape(to_string(c.name)), g(c.value),
          c.lower_is_better ? "≤" : "≥", g(c.threshold),
          std::isfinite(m) ? fmt::format(", margin {}{}", g(m),
                                         std::isfinite(rel) ? fmt::format(" ({:+.1f} % of the threshold)", 100 * rel)
                                                            : std::string())
                           : std::string(" (the value could not be computed)"));
      if (!c.detail.empty()) failing += "<li class=\"muted\">" + html_escape(c.detail) + "</li>";
    }
    if (failing.empty())
      failing = a.checks.empty() ? "<span class=\"muted\">no thresholds set</span>"
                                 : fmt::format("none of {} checks", a.checks.size());
    else
      failing = "<ul>" + failing + "</ul>";
    const analysis::ModelCalibration* m = a.model(a.scores_model);
    std::string claim;
    if (m && m->accuracy)
      claim = fmt::format(
          "vector U<sub>95</sub> = {} µT, |B| U<sub>95</sub> = {} µT, angle U<sub>95</sub> = {}°. "
          "Basis: {}",
          g(m->accuracy->vector_U95_uT), g(m->accuracy->magnitude_U95_uT), g(m->accuracy->angle_U95_deg),
          html_escape(m->accuracy->basis));
    else
      claim = "<span class=\"muted\">no accuracy claim: the budget could not be propagated</span>";
    if (!a.verdict_basis.empty() && !(m && m->accuracy && m->accuracy->basis == a.verdict_basis))
      claim += " <span class=\"muted\">" + html_escape(a.verdict_basis) + "</span>";
    s += fmt::format(
        "<tr><td class=\"l\"><a href=\"#{}\">{}</a></td><td class=\"l {}\">{}</td><td class=\"l\">{}</td><td "
        "class=\"l\">{}</td><td class=\"l\">{}</td></tr>",
        section_id("sensor", a.name), html_escape(a.name), css_class(v), html_escape(to_string(v)),
        html_escape(to_string(a.scores_model)), failing, claim);
  }
  return s + "</tbody></table></div></section>";
}

}  // namespace hh::reports
