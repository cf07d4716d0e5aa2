// SPDX-License-Identifier: MIT
#include "reports/sphere_view.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/LU>
#include <fmt/format.h>

#include "common/html_escape.hpp"
#include "reports/report_ids.hpp"
#include "reports/svg_plot.hpp"

namespace hh::reports {
namespace {

using analysis::ModelCalibration;

// The calibration the views show: the verdict's model when it was fitted, else vector, else full.
const ModelCalibration* shown_model(const analysis::SensorAnalysis& a) {
  for (const Model k : {a.scores_model, Model::vector, Model::full})
    if (const auto* m = a.model(k); m && m->ok) return m;
  return nullptr;
}

void append_xyz(std::string& out, const Eigen::Vector3d& v) {
  fmt::format_to(std::back_inserter(out), "{}{:.2f},{:.2f},{:.2f}", out.back() == '[' ? "" : ",", v.x(), v.y(),
                 v.z());
}

// A viridis-like sequential scale (perceptually ordered, readable with colour vision deficiencies).
std::string scale_colour(double t) {
  static const double stops[5][3] = {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * 4;
  const int i = std::min(3, static_cast<int>(t));
  const double f = t - i;
  const auto c = [&](int k) {
    return static_cast<int>(std::lround(stops[i][k] + f * (stops[i + 1][k] - stops[i][k])));
  };
  return fmt::format("#{:02x}{:02x}{:02x}", c(0), c(1), c(2));
}

// The scenario's limit on a per-set-point vector error, when it sets one (p95 first: closest to a per-point
// limit).
std::optional<std::pair<std::string, double>> vector_limit(const analysis::SensorAnalysis& a) {
  for (const CheckName name : {CheckName::vector_p95_uT, CheckName::vector_rms_uT})
    for (const auto& c : a.checks)
      if (c.name == name) return std::make_pair(std::string(to_string(name)), c.threshold);
  return std::nullopt;
}

}  // namespace

EqualAreaPoint lambert_equal_area(const Eigen::Vector3d& direction) {
  const double n = direction.norm();
  if (!(n > 0) || !std::isfinite(n)) throw std::invalid_argument("lambert_equal_area: zero or non-finite direction");
  const Eigen::Vector3d u = direction / n;
  if (u.z() >= 0) {
    const double f = std::sqrt(2.0 / (1.0 + u.z()));
    return {true, u.x() * f, u.y() * f};
  }
  const double f = std::sqrt(2.0 / (1.0 - u.z()));
  return {false, -u.x() * f, u.y() * f};
}

std::string sphere3d_section(const analysis::SensorAnalysis& a, const analysis::RunRecord& record) {
  const std::string id = section_id("sphere3d", a.name);
  std::string s = "<div id=\"" + id + "\" class=\"figure keep\"><h3>Samples on the sphere, in 3D</h3>";
  const ModelCalibration* m = shown_model(a);
  std::vector<const store::SampleRecord*> samples;
  if (const auto all = record.samples.find(a.name); all != record.samples.end())
    for (const auto& x : all->second)
      if (const auto* p = record.setpoint(x.setpoint);
          !x.flags && p && (p->role == store::SetpointRole::fit || p->role == store::SetpointRole::holdout))
        samples.push_back(&x);
  if (samples.empty()) return s + "<p class=\"muted\">No unflagged sphere-sweep samples to show.</p></div>";
  const std::size_t stride = (samples.size() + kSphereViewPoints - 1) / kSphereViewPoints;
  std::string raw = "[", cal = "[";
  std::size_t shown = 0;
  for (std::size_t i = 0; i < samples.size(); i += stride, ++shown) {
    const Eigen::Vector3d& r = samples[i]->field_uT;
    append_xyz(raw, r);
    if (m) append_xyz(cal, m->Kc * r + m->bc);
  }
  raw += "]", cal += "]";
  std::string fit = "null";
  if (m && std::abs(m->Kc.determinant()) > 0) {
    double h0 = m->H0;
    if (!(h0 > 0)) {  // a model without its own |B|: the mean calibrated magnitude
      h0 = 0;
      for (const auto* x : samples) h0 += (m->Kc * x->field_uT + m->bc).norm();
      h0 /= static_cast<double>(samples.size());
    }
    const Eigen::Matrix3d k = m->Kc.inverse();
    fit = fmt::format(
        "{{\"Kinv\":[{:.8g},{:.8g},{:.8g},{:.8g},{:.8g},{:.8g},{:.8g},{:.8g},{:.8g}],"
        "\"bc\":[{:.6g},{:.6g},{:.6g}],\"H0\":{:.6g},\"model\":\"{}\"}}",
        k(0, 0), k(0, 1), k(0, 2), k(1, 0), k(1, 1), k(1, 2), k(2, 0), k(2, 1), k(2, 2), m->bc.x(), m->bc.y(),
        m->bc.z(), h0, to_string(m->kind));
  }
  s += fmt::format(
      "<p class=\"muted\">{} of {} unflagged sphere-sweep samples (every {}{}), raw as the driver gave them and "
      "calibrated by the {} model, with the fitted ellipsoid (raw) and its sphere (calibrated). Drag to rotate, "
      "wheel or +/− to zoom; the checkboxes show or hide each layer. Axes in µT, cage frame.</p>",
      shown, samples.size(), stride, stride == 1 ? "" : fmt::format(": decimated to at most {}", kSphereViewPoints),
      m ? html_escape(to_string(m->kind)) : std::string("(none fitted)"));
  s += fmt::format(
      "<div class=\"viewer\"><canvas class=\"sphere3d\" width=\"640\" height=\"480\" data-src=\"{0}-data\" "
      "aria-label=\"3D view of the samples of {1}\"></canvas><div class=\"viewer-legend\">"
      "<label><input type=\"checkbox\" data-layer=\"raw\" checked> <span class=\"key\" style=\"background:{2}\">"
      "</span> raw samples</label><label><input type=\"checkbox\" data-layer=\"cal\" checked{5}> <span "
      "class=\"key\" style=\"background:{3}\"></span> calibrated samples</label><label><input type=\"checkbox\" "
      "data-layer=\"fit\" checked{5}> <span class=\"key line\" style=\"border-color:{4}\"></span> fitted "
      "ellipsoid / sphere</label><button type=\"button\" data-action=\"reset\">reset view</button></div></div>",
      id, html_escape(a.name), palette::vermillion, palette::blue, "#555555", m ? "" : " disabled");
  s += "<script type=\"application/json\" id=\"" + id + "-data\">{\"raw\":" + raw + ",\"cal\":" + cal +
       ",\"fit\":" + fit + "}</script>";
  return s + "</div>";
}

std::string direction_error_section(const analysis::SensorAnalysis& a, const analysis::RunRecord& record) {
  std::string s = "<div id=\"" + section_id("direction-error", a.name) +
                  "\" class=\"figure keep\"><h3>Hold-out error over the sphere of directions</h3>";
  struct Point {
    EqualAreaPoint p;
    double error;
  };
  std::vector<Point> points;
  for (const auto& [index, error] : a.residual_per_setpoint) {
    const auto* sp = record.setpoint(index);
    const Eigen::Vector3d b = sp ? sp->commanded_uT : Eigen::Vector3d(Eigen::Vector3d::Zero());
    if (b.norm() > 0 && std::isfinite(error)) points.push_back({lambert_equal_area(b), error});
  }
  if (points.empty()) return s + "<p class=\"muted\">No hold-out set points scored (vector model).</p></div>";
  const auto limit = vector_limit(a);
  double hi = 0;
  for (const auto& p : points) hi = std::max(hi, p.error);
  if (limit) hi = std::max(hi, limit->second);
  if (!(hi > 0)) hi = 1;
  s += fmt::format(
      "<p class=\"muted\">Each marker is one hold-out set point: |h − B<sub>cmd</sub>| of its dwell mean (vector "
      "model, µT) at the direction of its commanded field, in Lambert's azimuthal equal-area projection (equal "
      "areas of the sphere are equal areas here, so a cluster is a cluster). Left: the upper hemisphere (z ≥ 0) "
      "seen from +z; right: the lower one seen from −z, so the two discs are the halves of a globe laid open. "
      "Rings at 30° and 60° from each pole, the rim is the equator.{}</p>",
      limit ? fmt::format(" Markers ringed in black exceed the scenario's {} = {} µT.", html_escape(limit->first),
                          fmt::format("{:.4g}", limit->second))
            : std::string());
  constexpr double R = 120, pad = 34, disc = 2 * R + 2 * pad;
  const double width = 2 * disc + 110, height = disc + 30;
  s += fmt::format(
      R"(<div class="wide"><svg xmlns="http://www.w3.org/2000/svg" width="{0:.0f}" height="{1:.0f}" viewBox="0 0 {0:.0f} {1:.0f}" role="img">)",
      width, height);
  for (int h = 0; h < 2; ++h) {
    const double cx = pad + R + h * disc, cy = 26 + pad + R;
    s += fmt::format(
        R"svg(<text x="{:.1f}" y="16" font-size="12" font-weight="bold" text-anchor="middle">{}</text>)svg", cx,
        h == 0 ? "upper hemisphere (z ≥ 0), from +z" : "lower hemisphere (z < 0), from −z");
    s += fmt::format(R"svg(<circle cx="{:.1f}" cy="{:.1f}" r="{:.1f}" fill="#f4f4f4" stroke="#888"/>)svg", cx, cy, R);
    for (const double deg : {30.0, 60.0})
      s += fmt::format(
          R"svg(<circle cx="{:.1f}" cy="{:.1f}" r="{:.1f}" fill="none" stroke="#ccc" stroke-dasharray="3 3"/>)svg",
          cx, cy, R * 2 * std::sin(deg * M_PI / 360) / std::sqrt(2.0));
    for (int k = 0; k < 4; ++k) {
      const double phi = k * M_PI / 4;
      s +=
          fmt::format(R"svg(<line x1="{:.1f}" y1="{:.1f}" x2="{:.1f}" y2="{:.1f}" stroke="#ddd"/>)svg",
                      cx - R * std::cos(phi), cy + R * std::sin(phi), cx + R * std::cos(phi), cy - R * std::sin(phi));
    }
    // Axis labels on the rim: +x right on the upper disc and left on the lower (seen from below), +y up on both.
    const double xs = h == 0 ? 1 : -1;
    s += fmt::format(R"svg(<text x="{:.1f}" y="{:.1f}" font-size="11" text-anchor="middle">+x</text>)svg",
                     cx + xs * (R + 14), cy + 4);
    s += fmt::format(R"svg(<text x="{:.1f}" y="{:.1f}" font-size="11" text-anchor="middle">−x</text>)svg",
                     cx - xs * (R + 14), cy + 4);
    s += fmt::format(R"svg(<text x="{:.1f}" y="{:.1f}" font-size="11" text-anchor="middle">+y</text>)svg", cx,
                     cy - R - 6);
    s += fmt::format(R"svg(<text x="{:.1f}" y="{:.1f}" font-size="11" text-anchor="middle">−y</text>)svg", cx,
                     cy + R + 15);
    s += fmt::format(R"svg(<text x="{:.1f}" y="{:.1f}" font-size="10" text-anchor="middle" fill="#666">{}</text>)svg",
                     cx + 8, cy - 4, h == 0 ? "+z" : "−z");
    // Largest errors last, so they are drawn on top.
    std::vector<const Point*> mine;
    for (const auto& p : points)
      if (p.p.upper == (h == 0)) mine.push_back(&p);
    std::sort(mine.begin(), mine.end(), [](const Point* l, const Point* r) { return l->error < r->error; });
    for (const Point* p : mine) {
      const bool over = limit && p->error > limit->second;
      s += fmt::format(
          R"svg(<circle cx="{:.1f}" cy="{:.1f}" r="5" fill="{}" stroke="{}" stroke-width="{}"><title>{:.4g} µT</title></circle>)svg",
          cx + R * p->p.x / std::sqrt(2.0), cy - R * p->p.y / std::sqrt(2.0), scale_colour(p->error / hi),
          over ? "#000" : "#fff", over ? 2 : 0.6, p->error);
    }
  }
  // The colour bar, beside the discs.
  const double bx = 2 * disc + 20, by = 40, bh = disc - 40;
  for (int i = 0; i < 50; ++i)
    s += fmt::format(R"svg(<rect x="{:.1f}" y="{:.1f}" width="16" height="{:.2f}" fill="{}"/>)svg", bx,
                     by + bh * (1 - (i + 1) / 50.0), bh / 50.0 + 0.3, scale_colour((i + 0.5) / 50.0));
  s += fmt::format(R"svg(<rect x="{:.1f}" y="{:.1f}" width="16" height="{:.1f}" fill="none" stroke="#888"/>)svg", bx,
                   by, bh);
  for (int i = 0; i <= 4; ++i)
    s += fmt::format(R"svg(<text x="{:.1f}" y="{:.1f}" font-size="10">{:.3g}</text>)svg", bx + 20,
                     by + bh * (1 - i / 4.0) + 3, hi * i / 4.0);
  if (limit)
    s += fmt::format(
        R"svg(<line x1="{0:.1f}" x2="{1:.1f}" y1="{2:.1f}" y2="{2:.1f}" stroke="#000" stroke-width="2"/><text x="{3:.1f}" y="{4:.1f}" font-size="10" text-anchor="end">limit</text>)svg",
        bx - 4, bx + 20, by + bh * (1 - limit->second / hi), bx - 6, by + bh * (1 - limit->second / hi) + 3);
  s += fmt::format(R"svg(<text x="{:.1f}" y="{:.1f}" font-size="11">error (µT)</text>)svg", bx - 8, by - 16);
  s += "</svg></div>";
  return s + "</div>";
}

}  // namespace hh::reports
