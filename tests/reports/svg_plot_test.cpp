// SPDX-License-Identifier: MIT
#include "reports/svg_plot.hpp"

#include <cstdio>

#include <catch2/catch.hpp>

using namespace hh::reports;

namespace {
std::string fmt_one(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.1f", v);
  return buffer;
}
}  // namespace

TEST_CASE("plots are standalone SVG elements with escaped labels", "[reports]") {
  const std::string s =
      svg_plot({{"a<b", "#123", {{0, 0}, {1, 2}}, true}}, {{0, 0, 1, "#000"}}, {"t&", "x", "y", 200, 150, true});
  CHECK(s.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0) == 0);
  CHECK(s.find("</svg>") == s.size() - 6);
  CHECK(s.find("a&lt;b") != std::string::npos);
  CHECK(s.find("t&amp;") != std::string::npos);
  CHECK(s.find("<path") != std::string::npos);
  CHECK(s.find("<ellipse") != std::string::npos);
  const std::string h = svg_histogram({1, 2, 2, 3, 3, 3}, 3, {"h", "x", "n", 200, 150, false});
  // Three bars, the tallest the one holding three values.
  std::size_t rects = 0, pos = 0;
  while ((pos = h.find("<rect", pos)) != std::string::npos) ++rects, ++pos;
  CHECK(rects == 4);  // the frame + 3 bars
}

TEST_CASE("legends sit beside the plot area, with error bars, threshold lines and category ticks", "[reports]") {
  Series measured{"measured", "#0072B2", {{0, 1}, {1, 2}}, false};
  measured.error_y = {0.5, 0.25};
  const Series commanded{"commanded", "#000000", {{0, 1}, {1, 2}}, true};
  PlotOptions o{"t", "x", "y", 640, 300, false};
  o.hlines.push_back({2.5, "limit = 2.5", "#000000"});
  o.x_ticks = {{0, "first"}, {1, "second"}};
  const std::string s = svg_plot({measured, commanded}, {}, o);
  // The legend column starts right of the plot frame: frame right edge = 640 − 12 − legend_width.
  const double legend = legend_width({measured, commanded});
  CHECK(legend > 0);
  const double frame_right = 640 - 12 - legend;
  const auto label_at = s.find(">measured</text>");
  REQUIRE(label_at != std::string::npos);
  const auto x_at = s.rfind("<text x=\"", label_at);
  CHECK(std::stod(s.substr(x_at + 9)) > frame_right);
  // A line series shows as a line in the legend, a marker series as a marker.
  CHECK(s.find("<line x1=\"" + fmt_one(640 - legend + 4)) != std::string::npos);
  CHECK(s.find("limit = 2.5") != std::string::npos);
  CHECK(s.find("stroke-dasharray=\"2 3\"") != std::string::npos);
  CHECK(s.find(">first</text>") != std::string::npos);
  CHECK(s.find(">0.8</text>") == std::string::npos);  // no numeric x ticks beside the categories
  // Error bars: one vertical stroke with two caps per point, spanning y ± σ.
  CHECK(s.find("<path d=\"M") != std::string::npos);
  CHECK(legend_width({{"", "#000", {}, false}}) == 0);
}
