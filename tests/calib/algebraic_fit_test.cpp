// SPDX-License-Identifier: MIT
#include "calib/algebraic_fit.hpp"

#include <Eigen/LU>
#include <catch2/catch.hpp>

#include "calib/calibrate.hpp"
#include "synthetic.hpp"

using namespace hh::calib;
using namespace hh::calib::test;

TEST_CASE("Hu et al. 2019 diagonal: an exact axis-aligned ellipsoid gives Kc = diag(H0/R), bc = -Kc·centre",
          "[calib][diagonal]") {
  const Eigen::Vector3d radii(55.0, 75.0, 40.0), centre(1.2, -0.9, 1.4);
  const Samples d = uniform_directions(400, 7);
  Samples raw(3, d.cols());
  for (Eigen::Index i = 0; i < d.cols(); ++i) raw.col(i) = radii.cwiseProduct(d.col(i)) + centre;

  const AxisAlignedFit fit = fit_axis_aligned_ellipsoid(raw);
  CHECK((fit.centre - centre).norm() < 1e-11);
  CHECK((fit.radii - radii).norm() < 1e-10);

  CalibrationOptions o;
  o.model = Model::diagonal;
  const CalibrationResult r = calibrate(raw, o);
  const double H0 = radii.mean();  // 56.666...
  CHECK(r.H0 == Approx(H0).epsilon(1e-13));
  for (int i = 0; i < 3; ++i) {
    CHECK(r.Kc(i, i) == Approx(H0 / radii[i]).epsilon(1e-12));
    CHECK(r.bc[i] == Approx(-H0 / radii[i] * centre[i]).epsilon(1e-11));
  }
  CHECK(r.Kc(0, 1) == 0.0);
  CHECK(r.iterations == 0);
  CHECK(r.residual_rms_uT < 1e-10);
}

TEST_CASE("general ellipsoid: exact data with cross terms gives Kc = H0·shape^(1/2), the symmetric square root",
          "[calib][full]") {
  const Truth t = cross_coupled_truth();
  const Samples d = uniform_directions(300, 3);
  Samples raw(3, d.cols());
  for (Eigen::Index i = 0; i < d.cols(); ++i) raw.col(i) = t.K * (t.H * d.col(i)) + t.b;
  const SphereMap m = sphere_map_of(fit_general_ellipsoid(raw));
  CHECK((m.Kc - m.Kc.transpose()).norm() < 1e-14);
  // Every calibrated sample lies on the sphere of radius H0, and H0 is the mean semi-axis.
  for (Eigen::Index i = 0; i < raw.cols(); ++i)
    CHECK((m.Kc * raw.col(i) + m.bc).norm() == Approx(m.H0).epsilon(1e-10));
  const Eigen::Vector3d s = singular_values(t.K);
  CHECK(m.H0 == Approx(t.H * s.mean()).epsilon(1e-10));
  CHECK((-m.Kc.inverse() * m.bc - t.b).norm() < 1e-9);
}
