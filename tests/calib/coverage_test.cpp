// SPDX-License-Identifier: MIT
#include "calib/coverage.hpp"

#include <cmath>

#include <catch2/catch.hpp>
#include <libqhullcpp/Qhull.h>

#include "calib/calibrate.hpp"
#include "synthetic.hpp"

using namespace hh::calib;
using namespace hh::calib::test;

TEST_CASE("hull volume of known solids", "[calib][coverage]") {
  Samples cube(3, 9);
  cube << 0, 1, 0, 0, 1, 1, 0, 1, 0.5,  //
      0, 0, 1, 0, 1, 0, 1, 1, 0.5,      //
      0, 0, 0, 1, 0, 1, 1, 1, 0.5;
  CHECK(hull_volume(cube) == Approx(1.0).epsilon(1e-14));
  Samples tetra(3, 4);
  tetra << 0, 2, 0, 0,  //
      0, 0, 3, 0,       //
      0, 0, 0, 4;
  CHECK(hull_volume(tetra) == Approx(4.0).epsilon(1e-14));
}

TEST_CASE("coverage from the raw hull equals the hull of the calibrated samples (affine invariance)",
          "[calib][coverage]") {
  const Truth t = cross_coupled_truth();
  const Samples raw = make_raw(uniform_directions(2000, 5), t, 6);
  const CalibrationResult r = calibrate(raw, CalibrationOptions{});
  const Samples calibrated = (r.Kc * raw).colwise() + r.bc;
  const double direct = hull_volume(calibrated) / (4.0 / 3.0 * M_PI * std::pow(r.H0, 3));
  REQUIRE(r.coverage);
  CHECK(*r.coverage == Approx(direct).epsilon(1e-11));
}

TEST_CASE("an empty 45° cap costs its share of the sphere's volume", "[calib][coverage]") {
  // Spherical segment of height h = R(1 − cos 45°): V = πh²(3R − h)/3, a fraction 0.0581 of the sphere.
  const double h = 1 - std::cos(M_PI / 4);
  const double segment_fraction = M_PI * h * h * (3 - h) / 3 / (4.0 / 3.0 * M_PI);
  Truth t;  // ideal sensor, small noise
  t.sigma = 1e-4;
  CalibrationOptions o;
  o.field_magnitude_uT = t.H;
  const int n = 20000;
  const double full = *calibrate(make_raw(fibonacci_directions(n), t, 1), o).coverage;
  // Same density of directions outside the cap: n·(1 − cap solid-angle fraction) samples.
  const double capped = *calibrate(make_raw(directions_missing_cap(n, 45.0, 2), t, 3), o).coverage;
  CHECK(full == Approx(1.0).margin(2e-3));
  CHECK(capped / full == Approx(1.0 - segment_fraction).margin(5e-3));
}

TEST_CASE("the hull ratio mostly counts samples: 100 on a full sphere score below 300 missing a 45° cap",
          "[calib][coverage]") {
  Truth t;
  t.sigma = 0.01;
  CalibrationOptions o;
  o.noise_sigma_uT = t.sigma;
  const CalibrationResult sparse = calibrate(make_raw(uniform_directions(100, 8), t, 9), o);
  const CalibrationResult capped = calibrate(make_raw(directions_missing_cap(300, 45.0, 10), t, 11), o);
  CHECK(*sparse.coverage < *capped.coverage);
  // The predicted sigmas tell the physical story: the capped set is better overall (3x the samples) but its
  // z offset, along the gap, is the least determined of its axes.
  CHECK(capped.predicted_sigma_offset_nT.x() < sparse.predicted_sigma_offset_nT.x());
  CHECK(capped.predicted_sigma_offset_nT.z() > 1.2 * capped.predicted_sigma_offset_nT.x());
}

TEST_CASE("the two-halves hull of a large sample set is the hull of all of it", "[calib][coverage]") {
  const Samples raw =
      make_raw(uniform_directions(static_cast<int>(kSplitHullAbove) + 50000, 12), cross_coupled_truth(), 13);
  orgQhull::Qhull direct;
  direct.runQhull("", 3, static_cast<int>(raw.cols()), raw.data(), kQhullOptions);
  CHECK(hull_volume(raw) == Approx(direct.volume()).epsilon(1e-12));
}
