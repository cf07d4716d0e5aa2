// SPDX-License-Identifier: MIT
#include "reports/html_tables.hpp"

#include <vector>

namespace hh::reports {
namespace {

constexpr std::string_view kWrapOpen = "<div class=\"wide\">";

bool opens_table(std::string_view rest) {
  return rest.starts_with("<table") && rest.size() > 6 && (rest[6] == '>' || rest[6] == ' ');
}

}  // namespace

std::string finish_tables(std::string_view html) {
  std::string out;
  out.reserve(html.size() + html.size() / 32);
  struct Open {
    bool wrapped_here = false, tbody = false;
  };
  std::vector<Open> open;  // the outermost table's state at index 0; nested ones are only counted
  std::size_t i = 0;
  while (i < html.size()) {
    const std::size_t lt = html.find('<', i);
    if (lt == std::string_view::npos) {
      out.append(html.substr(i));
      break;
    }
    out.append(html.substr(i, lt - i));
    const std::string_view rest = html.substr(lt);
    if (opens_table(rest)) {
      const std::size_t gt = html.find('>', lt);
      if (gt == std::string_view::npos) {  // not HTML we wrote: copy the rest as it is
        out.append(rest);
        break;
      }
      Open state;
      if (open.empty()) {
        state.wrapped_here = !std::string_view(out).ends_with(kWrapOpen);
        if (state.wrapped_here) out += kWrapOpen;
      }
      out.append(html.substr(lt, gt + 1 - lt));
      i = gt + 1;
      if (open.empty() && html.substr(i).starts_with("<tr><th")) {
        const std::size_t end = html.find("</tr>", i);
        if (end != std::string_view::npos) {
          const std::string_view row = html.substr(i, end + 5 - i);
          if (row.find("<td") == std::string_view::npos && row.find("<table") == std::string_view::npos) {
            out += "<thead>";
            out.append(row);
            out += "</thead><tbody>";
            state.tbody = true;
            i = end + 5;
          }
        }
      }
      open.push_back(state);
      continue;
    }
    if (rest.starts_with("</table>") && !open.empty()) {
      const Open state = open.back();
      open.pop_back();
      if (state.tbody) out += "</tbody>";
      out += "</table>";
      if (open.empty() && state.wrapped_here) out += "</div>";
      i = lt + 8;
      continue;
    }
    out += '<';
    i = lt + 1;
  }
  return out;
}

}  // namespace hh::reports
