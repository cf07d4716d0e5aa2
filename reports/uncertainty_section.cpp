// SPDX-License-Identifier: MIT
#include "reports/uncertainty_section.hpp"

#include <algorithm>
#include <array>
#include <utility>

#include <fmt/format.h>

#include "common/html_escape.hpp"
#include "reports/report_ids.hpp"
#include "reports/svg_plot.hpp"

namespace hh::reports {
namespace {

using analysis::ModelCalibration;
using analysis::SensorAnalysis;

std::string g(double v, int precision = 3) { return fmt::format("{:.{}g}", v, precision); }
std::string v3(const Eigen::Vector3d& v, int precision = 3) {
  return g(v.x(), precision) + ", " + g(v.y(), precision) + ", " + g(v.z(), precision);
}

std::string percent(double share) { return fmt::format("{:.0f}", 100 * share); }
std::string percent3(const metrology::FigureVariances& s, Eigen::Index from) {
  return percent(s(from)) + ", " + percent(s(from + 1)) + ", " + percent(s(from + 2)) + " %";
}

// The line with the largest share of each figure's variance, as one sentence: a reader sees at once whether the
// cage's statement or the sensor's own noise sets the σ.
std::string largest_shares(const metrology::Budget& b) {
  const metrology::SourceFigures& total = b.line("total").figures;
  std::array<std::pair<const metrology::BudgetLine*, double>, 7> top{};
  for (const auto& l : b.lines) {
    if (l.source == "total") continue;
    const metrology::FigureVariances s = metrology::variance_shares(l.figures, total);
    for (std::size_t k = 0; k < top.size(); ++k)
      if (s(Eigen::Index(k)) > top[k].second) top[k] = {&l, s(Eigen::Index(k))};
  }
  const auto group = [&](const char* what, std::size_t from, std::size_t n) -> std::string {
    const auto* first = top[from].first;
    bool same = first != nullptr;
    double lo = 1, hi = 0;
    for (std::size_t k = from; k < from + n; ++k) {
      same = same && top[k].first == first;
      lo = std::min(lo, top[k].second);
      hi = std::max(hi, top[k].second);
    }
    if (same)
      return fmt::format("{}: {} ({}{} %)", what, html_escape(first->source), lo == hi ? "" : percent(lo) + "–",
                         percent(hi));
    std::string parts;
    const char* axis[] = {"x", "y", "z"};
    for (std::size_t k = from; k < from + n; ++k)
      if (top[k].first)
        parts += fmt::format("{}{} {} ({} %)", parts.empty() ? "" : ", ", axis[k - from],
                             html_escape(top[k].first->source), percent(top[k].second));
    return fmt::format("{}: {}", what, parts.empty() ? "none" : parts);
  };
  return "<p>Largest share of the variance: " + group("offset", 0, 3) + "; " + group("scale", 3, 3) + "; " +
         group("angle", 6, 1) + ".</p>";
}

std::string budget_table(const ModelCalibration& m) {
  std::string s = fmt::format(
      "<h4>{}</h4><table><tr><th class=\"l\">Source</th><th>Offset x, y, z (nT)</th><th>Scale x, y, z "
      "(ppm)</th><th>Angle (arcsec)</th></tr>",
      html_escape(to_string(m.kind)));
  const metrology::SourceFigures& total = m.budget->line("total").figures;
  for (const auto& l : m.budget->lines) {
    if (l.source != "total" && l.covariance.isZero()) continue;
    const bool is_total = l.source == "total";
    // Each line's share of each figure's variance under its σ (the lines are independent: they sum to 100 %).
    const metrology::FigureVariances share = metrology::variance_shares(l.figures, total);
    const auto cell = [&](const std::string& value, const std::string& shares) {
      return value + "<br><span class=\"muted\">" + shares + "</span>";
    };
    s += fmt::format("<tr><td class=\"l\">{}{}{}</td><td>{}</td><td>{}</td><td>{}</td></tr>", is_total ? "<b>" : "",
                     html_escape(l.source), is_total ? "</b>" : "", cell(v3(l.figures.offset_nT), percent3(share, 0)),
                     cell(v3(l.figures.scale_ppm), percent3(share, 3)),
                     cell(g(l.figures.angle_arcsec), percent(share(6)) + " %"));
  }
  s += "</table>" + largest_shares(*m.budget);
  if (m.accuracy)
    s += fmt::format(
        "<p>Calibrated reading ({}): vector U<sub>95</sub> = {} µT, magnitude U<sub>95</sub> = {} µT, angle "
        "U<sub>95</sub> = {}°. {}</p>",
        html_escape(to_string(m.kind)), g(m.accuracy->vector_U95_uT), g(m.accuracy->magnitude_U95_uT),
        g(m.accuracy->angle_U95_deg), html_escape(m.accuracy->basis));
  return s;
}

std::string linearity_plot(const SensorAnalysis& a) {
  const auto& l = *a.linearity;
  Series points{"scale error ±1σ", palette::blue, {}, false};
  points.marker_radius = 3.5;
  for (std::size_t i = 0; i < l.magnitudes_uT.size(); ++i) {
    points.points.emplace_back(l.magnitudes_uT[i], l.scale_error_ppm[i]);
    points.error_y.push_back(l.scale_error_sigma_ppm[i]);
  }
  const std::vector<Series> series{points};
  PlotOptions o;
  o.title = "Linearity (" + std::string(to_string(a.scores_model)) + "): scale error, ±1σ";
  o.x_label = "commanded |B| (µT)";
  o.y_label = "scale error (ppm)";
  return svg_plot(series, {}, o);
}

}  // namespace

std::string uncertainty_section(const SensorAnalysis& a, const analysis::RunAnalysis& run) {
  std::string s = "<div id=\"" + section_id("budget", a.name) + "\"><h3>Uncertainty budget</h3>";
  s += "<p class=\"muted\">1σ per source of the calibration as it is scored (R·Kc, R·bc), propagated by " +
       html_escape(run.propagation) + "; under each figure, the source's share of its variance (the sources are " +
       "independent: their shares sum to 100 %). Commanded fields: " + html_escape(run.current_choice) + "</p>";
  bool any = false;
  for (const auto& m : a.models)
    if (m.ok && m.budget) {
      s += budget_table(m);
      any = true;
    }
  if (!any) s += "<p>No budget could be propagated (see the warnings).</p>";
  if (!a.verdict_basis.empty()) s += "<p>Basis of the accuracy claim: " + html_escape(a.verdict_basis) + "</p>";
  s += "</div>";

  s += "<div id=\"" + section_id("linearity", a.name) + "\"><h3>Linearity, zero field, axis sweeps (" +
       html_escape(to_string(a.scores_model)) + ")</h3>";
  if (a.linearity) {
    s += fmt::format(
        "<p>Magnitude steps: slope {} ± {} ppm per 10 µT; largest deviation from the best straight line {} "
        "nT.</p>",
        g(a.linearity->slope_ppm_per_10uT), g(a.linearity->slope_sigma_ppm_per_10uT),
        g(a.linearity->max_deviation_nT));
    s += "<div class=\"plots\">" + linearity_plot(a) + "</div>";
  } else {
    s += "<p class=\"muted\">No magnitude steps scored.</p>";
  }
  if (a.zero_field)
    s += fmt::format("<p>Zero-field offset over {} null step(s): ({}) nT, 1σ ({}) nT.</p>", a.zero_field->steps,
                     v3(a.zero_field->offset_nT), v3(a.zero_field->sigma_nT));
  else
    s += "<p class=\"muted\">Zero-field offset: no null steps scored.</p>";
  if (a.axis_sweeps)
    s += fmt::format(
        "<p>Axis sweeps: scale error x, y, z ({}) ppm; orthogonality (x,y), (x,z), (y,z) ({}) arcsec.</p>",
        v3(a.axis_sweeps->scale_error_ppm), v3(a.axis_sweeps->orthogonality_arcsec));
  else
    s += "<p class=\"muted\">Axis sweeps: none scored.</p>";
  return s + "</div>";
}

}  // namespace hh::reports
