// SPDX-License-Identifier: MIT
// The magnetometer reference of `harness characterize`: its calibration read from a plain Kc/bc file or from a
// campaign's results.json (the command itself: characterize_test.cpp).
#include "runner/magnetometer_reference.hpp"

#include <catch2/catch.hpp>

#include "common/errors.hpp"
#include "run_process.hpp"

using namespace hh;
using Catch::Matchers::Contains;
using hh::test::TempDir;

TEST_CASE("reference calibrations load from a plain Kc/bc file or a campaign's results.json",
          "[runner][characterize]") {
  TempDir dir;
  const auto plain =
      dir.write("ref.json", R"({"Kc": [[1.01, 0, 0], [0, 0.99, 0], [0, 0, 1]], "bc": [0.5, -0.25, 2]})");
  const auto a = runner::load_reference_calibration(plain, "rm3100");
  CHECK(a.Kc(0, 0) == 1.01);
  CHECK(a.bc.y() == -0.25);
  const auto results = dir.write("results.json", R"({"sensors": {"rm3100": {"calibration": {"vector":
      {"Kc": [[2, 0, 0], [0, 2, 0], [0, 0, 2]], "bc": [1, 2, 3]}}}}})");
  const auto b = runner::load_reference_calibration(results, "rm3100");
  CHECK(b.Kc(2, 2) == 2);
  CHECK_THAT(b.source, Contains("sensors.rm3100.calibration.vector"));
  CHECK_THROWS_WITH(runner::load_reference_calibration(results, "mmc5983"),
                    Contains("no sensor 'mmc5983' (has: rm3100)"));
  CHECK_THROWS_AS(runner::load_reference_calibration(
                      dir.write("bad.json", R"({"Kc": [[1, 0], [0, 1]], "bc": [0, 0, 0]})"), "rm3100"),
                  InputError);
  CHECK_THROWS_AS(
      runner::load_reference_calibration(
          dir.write("zero.json", R"({"Kc": [[0, 0, 0], [0, 0, 0], [0, 0, 0]], "bc": [0, 0, 0]})"), "rm3100"),
      InputError);
}
