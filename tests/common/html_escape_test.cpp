// SPDX-License-Identifier: MIT
#include "common/html_escape.hpp"

#include <catch2/catch.hpp>

TEST_CASE("html_escape: the five markup characters become entities, everything else stays", "[html_escape]") {
  CHECK(hh::html_escape("") == "");
  CHECK(hh::html_escape("µT 3 ppm, 10″") == "µT 3 ppm, 10″");
  CHECK(hh::html_escape(R"(<a href="x" title='y'>&</a>)") ==
        "&lt;a href=&quot;x&quot; title=&#39;y&#39;&gt;&amp;&lt;/a&gt;");
  // An entity already in the text is text: its & is escaped again, so it shows as written.
  CHECK(hh::html_escape("&amp;") == "&amp;amp;");
}
