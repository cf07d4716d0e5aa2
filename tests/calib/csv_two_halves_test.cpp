// SPDX-License-Identifier: MIT
// The samples CSV reader's two-thread path (inputs above 4 MiB are parsed in two halves): the same table as
// one pass would give, line numbers right in the second half, the first error of the file reported. Run under
// ThreadSanitizer by .ci/run.
#include <string>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "calib_io/csv_error.hpp"
#include "calib_io/samples_csv.hpp"
#include "run_process.hpp"

using Catch::Matchers::Contains;
using hh::test::TempDir;

namespace {

// About 6 MiB: 200 000 rows.
std::string big_csv(int rows) {
  std::string s = "x,y,z,b\n";
  s.reserve(static_cast<std::size_t>(rows) * 32);
  for (int i = 0; i < rows; ++i) s += fmt::format("{},{}.5,-{}.25,50\n", i, i % 977, i % 61);
  return s;
}

}  // namespace

TEST_CASE("a large CSV is read in two halves into the table one pass would give", "[calib][csv][threads]") {
  TempDir dir;
  const int rows = 200000;
  const std::string text = big_csv(rows);
  REQUIRE(text.size() > (4u << 20));
  hh::calib_io::ColumnSpec spec;
  spec.magnitude = "b";
  const auto t = hh::calib_io::read_samples_csv(dir.write("big.csv", text), spec);
  REQUIRE(t.raw.cols() == rows);
  REQUIRE(t.magnitude_uT.size() == rows);
  for (const int i : {0, 1, rows / 2 - 1, rows / 2, rows / 2 + 1, rows - 1}) {
    INFO(i);
    CHECK(t.raw(0, i) == i);
    CHECK(t.raw(1, i) == (i % 977) + 0.5);
    CHECK(t.raw(2, i) == -(i % 61) - 0.25);
    CHECK(t.magnitude_uT(i) == 50);
  }
}

TEST_CASE("an error in either half names its own line, the first in the file wins", "[calib][csv][threads]") {
  TempDir dir;
  const int rows = 200000;
  std::string text = big_csv(rows);
  // Row 180000 (line 180002) is in the second half; row 1000 (line 1002) in the first.
  const auto break_row = [](std::string& s, int row) {
    std::size_t at = 0;
    for (int line = 0; line <= row; ++line) at = s.find('\n', at) + 1;
    s[at] = 'q';  // one character for another
  };
  std::string second = text;
  break_row(second, 180000);
  CHECK_THROWS_WITH(hh::calib_io::read_samples_csv(dir.write("second.csv", second)),
                    Contains("second.csv:180002: column 'x': 'q"));
  std::string both = second;
  break_row(both, 1000);
  CHECK_THROWS_WITH(hh::calib_io::read_samples_csv(dir.write("both.csv", both)),
                    Contains("both.csv:1002: column 'x'"));
}
