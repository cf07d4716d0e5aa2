// SPDX-License-Identifier: MIT
#pragma once
// Text placed in HTML or SVG, in element content or a quoted attribute: the five characters that could end
// either (& < > " ') become entities, as the HTML and XML specifications name them.
#include <string>
#include <string_view>

namespace hh {

[[nodiscard]] std::string html_escape(std::string_view text);

}  // namespace hh
