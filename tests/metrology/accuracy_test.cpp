// SPDX-License-Identifier: MIT
#include "metrology/accuracy.hpp"

#include <cmath>
#include <numbers>

#include <catch2/catch.hpp>

using namespace hh::metrology;

TEST_CASE("noise alone: U95 of a reading is 2σ per component, combined as the formulas say") {
  FitParams cal;  // identity
  const double s = 0.01;
  const ReadingAccuracy a =
      reading_accuracy_at_magnitude(cal, Matrix12d::Zero(), Eigen::Vector3d::Constant(s), 50.0, {}, 100);
  CHECK(a.vector_U95_uT == Approx(2 * std::sqrt(3.0) * s));
  CHECK(a.magnitude_U95_uT == Approx(2 * s));
  CHECK(a.angle_U95_deg == Approx(2 * std::sqrt(2.0) * s / 50 * 180 / std::numbers::pi));
  CHECK_THAT(a.basis, Catch::StartsWith("Relative to the configured cage (no stated uncertainty)") &&
                          Catch::Contains("k = 2") && Catch::Contains("100 directions at |B| = 50 µT"));
}

TEST_CASE("an offset uncertainty adds to every field, a scale uncertainty grows with |B|") {
  FitParams cal;
  Matrix12d cov = Matrix12d::Zero();
  cov(bc_index(0), bc_index(0)) = 0.1 * 0.1;
  Samples fields(3, 2);
  fields << 50, 0, 0, 50, 0, 0;  // along x and along y
  const ReadingAccuracy a = reading_accuracy(cal, cov, Eigen::Vector3d::Zero(), fields, {}, "hold-out set points");
  CHECK(a.vector_U95_per_field_uT[0] == Approx(0.2));
  CHECK(a.vector_U95_per_field_uT[1] == Approx(0.2));
  // Along x the bc_x error is a magnitude error, along y an angle error.
  CHECK(a.magnitude_U95_uT == Approx(2 * std::sqrt(0.01 / 2)));
  CHECK(a.angle_U95_deg == Approx(2 * std::sqrt(0.01 / 2500 / 2) * 180 / std::numbers::pi));
  CHECK_THAT(a.basis, Catch::Contains("2 hold-out set points"));

  Matrix12d scale = Matrix12d::Zero();
  scale(kc_index(2, 2), kc_index(2, 2)) = 1e-8;  // 100 ppm on z
  Samples z(3, 2);
  z << 0, 0, 0, 0, 10, 60;
  const ReadingAccuracy b = reading_accuracy(cal, scale, Eigen::Vector3d::Zero(), z, {});
  CHECK(b.vector_U95_per_field_uT[0] == Approx(2 * 1e-4 * 10));
  CHECK(b.vector_U95_per_field_uT[1] == Approx(2 * 1e-4 * 60));
}

TEST_CASE("the basis sentence names the reference or the cage's stated uncertainty") {
  CHECK_THAT(basis_sentence({.reference = "Overhauser 1234", .cage_uncertainty_source = {}}, "x"),
             Catch::StartsWith("Traceable to scalar reference Overhauser 1234;"));
  CHECK_THAT(basis_sentence({.reference = {}, .cage_uncertainty_source = "characterisation 2026-11-02"}, "x"),
             Catch::StartsWith("Includes the stated cage uncertainty from characterisation 2026-11-02;"));
}

TEST_CASE("reading accuracy refuses empty or zero fields and negative noise") {
  FitParams cal;
  CHECK_THROWS_AS(reading_accuracy(cal, Matrix12d::Zero(), Eigen::Vector3d::Zero(), Samples(3, 0), {}),
                  std::invalid_argument);
  CHECK_THROWS_WITH(reading_accuracy(cal, Matrix12d::Zero(), Eigen::Vector3d::Zero(), Samples::Zero(3, 1), {}),
                    Catch::Contains("field 0 is zero"));
  CHECK_THROWS_AS(reading_accuracy_at_magnitude(cal, Matrix12d::Zero(), Eigen::Vector3d(-1, 0, 0), 50, {}),
                  std::invalid_argument);
  CHECK_THROWS_AS(reading_accuracy_at_magnitude(cal, Matrix12d::Zero(), Eigen::Vector3d::Zero(), 0, {}),
                  std::invalid_argument);
  const Samples d = fibonacci_directions(50);
  CHECK((d.colwise().norm().array() - 1).abs().maxCoeff() < 1e-12);
  CHECK(d.rowwise().mean().norm() < 0.05);
}
