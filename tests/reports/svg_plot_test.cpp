// SPDX-License-Identifier: MIT
#include "reports/svg_plot.hpp"

#include <catch2/catch.hpp>

using namespace hh::reports;

TEST_CASE("escape makes scenario text safe inside HTML and SVG", "[reports]") {
  CHECK(escape(R"(<script>alert("x & y")</script> it's)") ==
        "&lt;script&gt;alert(&quot;x &amp; y&quot;)&lt;/script&gt; it&#39;s");
}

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
