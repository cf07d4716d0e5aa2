// SPDX-License-Identifier: MIT
#include <cmath>
#include <limits>

#include <catch2/catch.hpp>

#include "calib/calibrate.hpp"
#include "calib/errors.hpp"
#include "synthetic.hpp"

using namespace hh::calib;
using namespace hh::calib::test;
using Catch::Matchers::Contains;

TEST_CASE("rotation about one axis only is refused as planar", "[calib][degenerate]") {
  const Samples raw = make_raw(rotation_about_z(500, 30.0), cross_coupled_truth(), 1);
  for (Model m : {Model::diagonal, Model::full, Model::automatic})
    CHECK_THROWS_WITH(calibrate(raw, with_model(m)), Contains("planar"));
}

TEST_CASE("fewer samples than parameters are refused", "[calib][degenerate]") {
  const Samples raw = make_raw(uniform_directions(9, 2), cross_coupled_truth(), 3);
  CHECK_THROWS_WITH(calibrate(raw, with_model(Model::full)), Contains("9 parameters") && Contains("got 9"));
  CHECK_THROWS_WITH(calibrate(raw.leftCols(6), with_model(Model::diagonal)), Contains("6 parameters"));
  CHECK_NOTHROW(calibrate(raw.leftCols(7), with_model(Model::diagonal)));
}

TEST_CASE("a quadric that is not an ellipsoid is refused", "[calib][degenerate]") {
  // A hyperboloid of one sheet, x² + y² − z² = 30².
  Samples raw(3, 400);
  for (int i = 0; i < 400; ++i) {
    const double s = -1.0 + 2.0 * (i % 20) / 19.0, a = 2 * 3.141592653589793 * (i / 20) / 20.0 + 0.1 * i;
    raw.col(i) << 30 * std::cosh(s) * std::cos(a), 30 * std::cosh(s) * std::sin(a), 30 * std::sinh(s);
  }
  CHECK_THROWS_WITH(calibrate(raw, with_model(Model::full)), Contains("not an ellipsoid"));
  CHECK_THROWS_WITH(calibrate(raw, with_model(Model::diagonal)), Contains("not an ellipsoid"));
}

TEST_CASE("non-finite values are refused with the sample's index", "[calib][degenerate]") {
  Samples raw = make_raw(uniform_directions(100, 4), cross_coupled_truth(), 5);
  raw(1, 17) = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(calibrate(raw, with_model(Model::full)), Contains("sample 17") && Contains("non-finite"));
  raw(1, 17) = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(calibrate(raw, with_model(Model::diagonal)), CalibrationRefused);
}

TEST_CASE("coverage below --min-coverage is refused, naming the coverage", "[calib][degenerate]") {
  const Samples raw = make_raw(directions_missing_cap(500, 100.0, 6), cross_coupled_truth(), 7);
  CalibrationOptions o;
  o.min_coverage = 0.9;
  CHECK_THROWS_WITH(calibrate(raw, o), Contains("coverage") && Contains("0.9"));
  o.min_coverage = 0.05;
  CHECK(calibrate(raw, o).coverage.value() > 0.05);
}

TEST_CASE("invalid options are rejected", "[calib][degenerate]") {
  const Samples raw = make_raw(uniform_directions(100, 8), cross_coupled_truth(), 9);
  CalibrationOptions o;
  o.field_magnitude_uT = -1;
  CHECK_THROWS_AS(calibrate(raw, o), std::invalid_argument);
}
