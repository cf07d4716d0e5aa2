// SPDX-License-Identifier: MIT
#include "reports/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "common/html_escape.hpp"

namespace hh::reports {
namespace {

struct Range {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  void pad() {
    if (!(hi >= lo)) lo = 0, hi = 1;
    if (hi - lo < 1e-12) lo -= 0.5, hi += 0.5;
    const double m = 0.05 * (hi - lo);
    lo -= m;
    hi += m;
  }
};

// "Nice" tick step: 1, 2 or 5 times a power of ten, about `target` ticks over the range.
double tick_step(double span, int target) {
  const double raw = span / target;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double f : {1.0, 2.0, 5.0, 10.0})
    if (f * p >= raw) return f * p;
  return 10 * p;
}

struct Frame {
  double x0, x1, y0, y1;  // data range
  double left = 52, right = 12, top = 26, bottom = 40;
  int w, h;
  double sx(double x) const { return left + (x - x0) / (x1 - x0) * (w - left - right); }
  double sy(double y) const { return h - bottom - (y - y0) / (y1 - y0) * (h - top - bottom); }
};

std::string axes(const Frame& f, const PlotOptions& o) {
  std::string s;
  s += fmt::format(R"svg(<rect x="{:.1f}" y="{:.1f}" width="{:.1f}" height="{:.1f}" fill="none" stroke="#999"/>)svg",
                   f.left, f.top, f.w - f.left - f.right, f.h - f.top - f.bottom);
  const double xs = tick_step(f.x1 - f.x0, 5), ys = tick_step(f.y1 - f.y0, 5);
  for (const auto& [x, label] : o.x_ticks)
    s += fmt::format(
        R"svg(<line x1="{0:.1f}" x2="{0:.1f}" y1="{1:.1f}" y2="{2:.1f}" stroke="#ddd"/><text x="{0:.1f}" y="{3:.1f}" font-size="10" text-anchor="middle">{4}</text>)svg",
        f.sx(x), f.top, f.h - f.bottom, f.h - f.bottom + 13, html_escape(label));
  for (double x = std::ceil(f.x0 / xs) * xs; x <= f.x1 && o.x_ticks.empty(); x += xs)
    s += fmt::format(
        R"svg(<line x1="{0:.1f}" x2="{0:.1f}" y1="{1:.1f}" y2="{2:.1f}" stroke="#ddd"/><text x="{0:.1f}" y="{3:.1f}" font-size="10" text-anchor="middle">{4:g}</text>)svg",
        f.sx(x), f.top, f.h - f.bottom, f.h - f.bottom + 13, std::abs(x) < xs * 1e-9 ? 0.0 : x);
  for (double y = std::ceil(f.y0 / ys) * ys; y <= f.y1; y += ys)
    s += fmt::format(
        R"svg(<line x1="{0:.1f}" x2="{1:.1f}" y1="{2:.1f}" y2="{2:.1f}" stroke="#ddd"/><text x="{3:.1f}" y="{4:.1f}" font-size="10" text-anchor="end">{5:g}</text>)svg",
        f.left, f.w - f.right, f.sy(y), f.left - 4, f.sy(y) + 3, std::abs(y) < ys * 1e-9 ? 0.0 : y);
  s +=
      fmt::format(R"svg(<text x="{:.1f}" y="15" font-size="12" text-anchor="middle" font-weight="bold">{}</text>)svg",
                  f.w / 2.0, html_escape(o.title));
  s += fmt::format(R"svg(<text x="{:.1f}" y="{:.1f}" font-size="11" text-anchor="middle">{}</text>)svg",
                   (f.left + f.w - f.right) / 2, f.h - 6.0, html_escape(o.x_label));
  s += fmt::format(
      R"svg(<text x="12" y="{0:.1f}" font-size="11" text-anchor="middle" transform="rotate(-90 12 {0:.1f})">{1}</text>)svg",
      (f.top + f.h - f.bottom) / 2, html_escape(o.y_label));
  return s;
}

}  // namespace

double legend_width(const std::vector<Series>& series) {
  std::size_t longest = 0;
  for (const auto& s : series) longest = std::max(longest, s.label.size());
  // About 6 px a character at font-size 10, plus the 24 px key.
  return longest ? 30.0 + 6.0 * static_cast<double>(std::min<std::size_t>(longest, 28)) : 0.0;
}

namespace {

std::string legend_key(const Series& sr, double x, double y) {
  if (sr.line)
    return fmt::format(
        R"svg(<line x1="{:.1f}" x2="{:.1f}" y1="{:.1f}" y2="{:.1f}" stroke="{}" stroke-width="1.6"{}/>)svg", x,
        x + 18, y - 3, y - 3, html_escape(sr.colour), sr.dashed ? R"( stroke-dasharray="5 3")" : "");
  return fmt::format(R"svg(<circle cx="{:.1f}" cy="{:.1f}" r="{:.1f}" fill="{}"/>)svg", x + 9, y - 3,
                     std::max(2.5, sr.marker_radius), html_escape(sr.colour));
}

std::string threshold_lines(const Frame& f, const PlotOptions& o) {
  std::string s;
  for (const auto& h : o.hlines) {
    if (!(h.y >= f.y0 && h.y <= f.y1)) continue;
    s += fmt::format(
        R"svg(<line x1="{:.1f}" x2="{:.1f}" y1="{:.1f}" y2="{:.1f}" stroke="{}" stroke-width="1.2" stroke-dasharray="2 3"/><text x="{:.1f}" y="{:.1f}" font-size="10" text-anchor="end" fill="{}">{}</text>)svg",
        f.left, f.w - f.right, f.sy(h.y), f.sy(h.y), html_escape(h.colour), f.w - f.right - 3, f.sy(h.y) - 3,
        html_escape(h.colour), html_escape(h.label));
  }
  for (const auto& v : o.vlines) {
    if (!(v.y >= f.x0 && v.y <= f.x1)) continue;
    s += fmt::format(
        R"svg(<line x1="{0:.1f}" x2="{0:.1f}" y1="{1:.1f}" y2="{2:.1f}" stroke="{3}" stroke-width="1.2" stroke-dasharray="2 3"/><text x="{4:.1f}" y="{5:.1f}" font-size="10" fill="{3}">{6}</text>)svg",
        f.sx(v.y), f.top, f.h - f.bottom, html_escape(v.colour), f.sx(v.y) + 3, f.top + 11, html_escape(v.label));
  }
  return s;
}

}  // namespace

std::string svg_plot(const std::vector<Series>& series, const std::vector<Circle>& circles, const PlotOptions& o) {
  Range xr, yr;
  for (const auto& s : series)
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      const auto& [x, y] = s.points[i];
      xr.add(x), yr.add(y);
      if (i < s.error_y.size() && std::isfinite(s.error_y[i])) yr.add(y - s.error_y[i]), yr.add(y + s.error_y[i]);
    }
  for (const auto& c : circles) xr.add(c.cx - c.r), xr.add(c.cx + c.r), yr.add(c.cy - c.r), yr.add(c.cy + c.r);
  for (const auto& h : o.hlines) yr.add(h.y);
  for (const auto& v : o.vlines) xr.add(v.y);
  xr.pad();
  yr.pad();
  Frame f{.x0 = xr.lo, .x1 = xr.hi, .y0 = yr.lo, .y1 = yr.hi, .w = o.width, .h = o.height};
  const double legend = legend_width(series);
  f.right += legend;
  if (o.equal_axes) {
    // Widen the narrower range so one µT is as long on both axes.
    const double pw = f.w - f.left - f.right, ph = f.h - f.top - f.bottom;
    const double scale = std::max((f.x1 - f.x0) / pw, (f.y1 - f.y0) / ph);
    const double cx = (f.x0 + f.x1) / 2, cy = (f.y0 + f.y1) / 2;
    f.x0 = cx - scale * pw / 2, f.x1 = cx + scale * pw / 2, f.y0 = cy - scale * ph / 2, f.y1 = cy + scale * ph / 2;
  }
  std::string s = fmt::format(
      R"svg(<svg xmlns="http://www.w3.org/2000/svg" width="{0}" height="{1}" viewBox="0 0 {0} {1}" role="img">)svg",
      o.width, o.height);
  s += axes(f, o);
  for (const auto& c : circles) {
    const double rx = std::abs(f.sx(c.cx + c.r) - f.sx(c.cx)), ry = std::abs(f.sy(c.cy + c.r) - f.sy(c.cy));
    s += fmt::format(
        R"svg(<ellipse cx="{:.1f}" cy="{:.1f}" rx="{:.1f}" ry="{:.1f}" fill="none" stroke="{}" stroke-width="1.5"/>)svg",
        f.sx(c.cx), f.sy(c.cy), rx, ry, html_escape(c.colour));
  }
  s += threshold_lines(f, o);
  double legend_y = f.top + 12;
  for (const auto& sr : series) {
    if (!sr.error_y.empty()) {
      std::string d;
      for (std::size_t i = 0; i < sr.points.size() && i < sr.error_y.size(); ++i) {
        const auto& [x, y] = sr.points[i];
        const double e = sr.error_y[i];
        if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(e)) continue;
        const double px = f.sx(x);
        d += fmt::format(
            "M{0:.1f},{1:.1f} L{0:.1f},{2:.1f} M{3:.1f},{1:.1f} L{4:.1f},{1:.1f} M{3:.1f},{2:.1f} "
            "L{4:.1f},{2:.1f} ",
            px, f.sy(y - e), f.sy(y + e), px - 3, px + 3);
      }
      s += fmt::format(R"svg(<path d="{}" fill="none" stroke="{}" stroke-width="1"/>)svg", d, html_escape(sr.colour));
    }
    if (sr.line && sr.points.size() > 1) {
      std::string d;
      for (const auto& [x, y] : sr.points)
        if (std::isfinite(x) && std::isfinite(y))
          d += fmt::format("{}{:.1f},{:.1f}", d.empty() ? "M" : " L", f.sx(x), f.sy(y));
      s += fmt::format(R"svg(<path d="{}" fill="none" stroke="{}" stroke-width="1.4"{}/>)svg", d,
                       html_escape(sr.colour), sr.dashed ? R"( stroke-dasharray="5 3")" : "");
    } else {
      // Markers as zero-length subpaths with round caps: a dot of diameter stroke-width each, about a third of
      // the bytes of a <circle> per point (the sample clouds are most of a report's size).
      std::string d;
      for (const auto& [x, y] : sr.points)
        if (std::isfinite(x) && std::isfinite(y))
          fmt::format_to(std::back_inserter(d), "M{:.1f} {:.1f}h0", f.sx(x), f.sy(y));
      if (!d.empty())
        s += fmt::format(
            R"svg(<path class="markers" d="{}" fill="none" stroke="{}" stroke-opacity="0.75" stroke-width="{:.1f}" stroke-linecap="round"/>)svg",
            d, html_escape(sr.colour), 2 * sr.marker_radius);
    }
    if (!sr.label.empty()) {
      const double x = f.w - legend + 4;
      s += legend_key(sr, x, legend_y);
      s += fmt::format(R"svg(<text x="{:.1f}" y="{:.1f}" font-size="10">{}</text>)svg", x + 24, legend_y,
                       html_escape(sr.label));
      legend_y += 14;
    }
  }
  return s + "</svg>";
}

std::string svg_histogram(const std::vector<double>& values, int bins, const PlotOptions& o,
                          const std::string& colour) {
  Range r;
  for (double v : values) r.add(v);
  for (const auto& v : o.vlines) r.add(v.y);
  if (!(r.hi > r.lo)) r.pad();
  std::vector<int> counts(static_cast<std::size_t>(bins), 0);
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    const int b = std::clamp(static_cast<int>((v - r.lo) / (r.hi - r.lo) * bins), 0, bins - 1);
    ++counts[static_cast<std::size_t>(b)];
  }
  const int peak = std::max(1, *std::max_element(counts.begin(), counts.end()));
  Frame f{.x0 = r.lo, .x1 = r.hi, .y0 = 0, .y1 = peak * 1.05, .w = o.width, .h = o.height};
  std::string s = fmt::format(
      R"svg(<svg xmlns="http://www.w3.org/2000/svg" width="{0}" height="{1}" viewBox="0 0 {0} {1}" role="img">)svg",
      o.width, o.height);
  s += axes(f, o);
  const double bw = (r.hi - r.lo) / bins;
  s += fmt::format(R"svg(<g fill="{}">)svg", html_escape(colour));
  for (int b = 0; b < bins; ++b) {
    const double x0 = f.sx(r.lo + b * bw), x1 = f.sx(r.lo + (b + 1) * bw);
    const double y = f.sy(counts[static_cast<std::size_t>(b)]);
    s += fmt::format(R"svg(<rect x="{:.1f}" y="{:.1f}" width="{:.1f}" height="{:.1f}"/>)svg", x0, y,
                     std::max(0.5, x1 - x0 - 0.5), f.sy(0) - y);
  }
  return s + "</g>" + threshold_lines(f, o) + "</svg>";
}

}  // namespace hh::reports
