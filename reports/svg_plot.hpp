// SPDX-License-Identifier: MIT
#pragma once
// Small inline-SVG charts for the self-contained HTML report: scatter (with circles), lines, error bars,
// threshold lines, histogram. Every label is escaped; output is a standalone <svg> element. Legends sit in a
// column right of the plot area, never on the data; a line series shows as a line in the legend, a marker
// series as a marker, so commanded (lines) and measured (markers) read apart without relying on colour.
#include <string>
#include <utility>
#include <vector>

namespace hh::reports {

// The Okabe–Ito palette (Okabe & Ito 2008, "Color Universal Design"): distinguishable with the common colour
// vision deficiencies.
namespace palette {
inline constexpr const char* black = "#000000";
inline constexpr const char* orange = "#E69F00";
inline constexpr const char* sky_blue = "#56B4E9";
inline constexpr const char* bluish_green = "#009E73";
inline constexpr const char* yellow = "#F0E442";
inline constexpr const char* blue = "#0072B2";
inline constexpr const char* vermillion = "#D55E00";
inline constexpr const char* reddish_purple = "#CC79A7";
// One colour per axis x, y, z throughout the report.
inline constexpr const char* axis[3] = {vermillion, bluish_green, blue};
}  // namespace palette

struct Series {
  std::string label;
  std::string colour;  // CSS colour
  std::vector<std::pair<double, double>> points;
  bool line = false;  // connect the points
  bool dashed = false;
  std::vector<double> error_y = {};  // ±1σ bar per point (same length as points), or empty
  double marker_radius = 2.0;
};

// A horizontal line across the plot at y (a threshold), labelled at its right end.
struct HLine {
  double y = 0;
  std::string label;
  std::string colour = "#000000";
};

struct Circle {
  double cx = 0, cy = 0, r = 0;
  std::string colour;
};

struct PlotOptions {
  std::string title, x_label, y_label;
  int width = 640, height = 340;
  bool equal_axes = false;  // same scale on both axes (projections)
  std::vector<HLine> hlines = {};
  std::vector<HLine> vlines = {};
  std::vector<std::pair<double, std::string>> x_ticks =
      {};  // labelled ticks instead of numbers (categories)  // vertical lines at x = y-field (histogram thresholds)
};

// Width of the legend column for these series (0 when none is labelled).
[[nodiscard]] double legend_width(const std::vector<Series>& series);

[[nodiscard]] std::string svg_plot(const std::vector<Series>& series, const std::vector<Circle>& circles,
                                   const PlotOptions& options);

// Bars of `bins` equal-width bins over the values' range.
[[nodiscard]] std::string svg_histogram(const std::vector<double>& values, int bins, const PlotOptions& options,
                                        const std::string& colour = "#3568a8");

}  // namespace hh::reports
