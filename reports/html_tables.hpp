// SPDX-License-Identifier: MIT
#pragma once
// The report's tables made fit for narrow screens and print, in one pass over the finished page: every
// outermost <table> is wrapped in <div class="wide"> (scrolls sideways on a narrow screen instead of being
// cut), and a first row made only of <th> cells becomes a <thead> (repeated on every printed page the table
// spans), the rest a <tbody>. Tables already so wrapped, or with their own <thead>, are left as they are;
// tables nested in cells are never touched.
#include <string>
#include <string_view>

namespace hh::reports {

[[nodiscard]] std::string finish_tables(std::string_view html);

}  // namespace hh::reports
