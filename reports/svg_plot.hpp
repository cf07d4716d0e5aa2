// SPDX-License-Identifier: MIT
#pragma once
// Small inline-SVG charts for the self-contained HTML report: scatter (with circles), lines, histogram.
// Every label is escaped; output is a standalone <svg> element.
#include <string>
#include <utility>
#include <vector>

namespace hh::reports {

struct Series {
  std::string label;
  std::string colour;  // CSS colour
  std::vector<std::pair<double, double>> points;
  bool line = false;  // connect the points
};

struct Circle {
  double cx = 0, cy = 0, r = 0;
  std::string colour;
};

struct PlotOptions {
  std::string title, x_label, y_label;
  int width = 360, height = 300;
  bool equal_axes = false;  // same scale on both axes (projections)
};

[[nodiscard]] std::string svg_plot(const std::vector<Series>& series, const std::vector<Circle>& circles,
                                   const PlotOptions& options);

// Bars of `bins` equal-width bins over the values' range.
[[nodiscard]] std::string svg_histogram(const std::vector<double>& values, int bins, const PlotOptions& options,
                                        const std::string& colour = "#3568a8");

// HTML/XML escaping of &, <, >, " and '.
[[nodiscard]] std::string escape(const std::string& text);

}  // namespace hh::reports
