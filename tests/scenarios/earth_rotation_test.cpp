// SPDX-License-Identifier: MIT
// TEME to ECEF: the IAU 1982 GMST against a published value, and the polar-motion matrix putting the pole where
// the IERS says it is.
#include "scenarios/earth_rotation.hpp"

#include <chrono>
#include <cmath>
#include <numbers>

#include <catch2/catch.hpp>

#include "common/errors.hpp"

using namespace hh::scenarios;

namespace {
constexpr double deg = std::numbers::pi / 180;
constexpr double arcsec = deg / 3600;
}  // namespace

TEST_CASE("GMST (IAU 1982) matches Vallado's worked example", "[earth-rotation]") {
  // Vallado, Fundamentals of Astrodynamics and Applications, Example 3-5: 1992-08-20 12:14 UT1 gives
  // θ_GMST = 152.578787810°.
  using namespace std::chrono;
  const auto t = sys_days{year{1992} / August / 20} + hours{12} + minutes{14};
  CHECK(gmst_rad(t) / deg == Approx(152.578787810).margin(2e-9));
  // The same instant as days from J2000 (JD 2448855.009722... − 2451545.0).
  CHECK(gmst_iau82_rad(2448855.0097222222 - 2451545.0) / deg == Approx(152.578787810).margin(1e-8));
  // One sidereal day later the angle is back (to the rate's second-order term).
  CHECK(gmst_rad(t + duration_cast<nanoseconds>(duration<double>(86164.0905))) / deg ==
        Approx(152.578787810).margin(1e-4));
}

TEST_CASE("ECEF from TEME: R3(GMST), then polar motion puts the pole at (xp, -yp)", "[earth-rotation]") {
  using namespace std::chrono;
  const auto t = sys_days{year{2025} / August / 1};
  const Eigen::Matrix3d r = ecef_from_teme(t);
  CHECK((r * r.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-15);
  // TEME's x axis (the mean equinox) is at longitude −GMST.
  const Eigen::Vector3d x = r * Eigen::Vector3d::UnitX();
  CHECK(std::atan2(x.y(), x.x()) == Approx(std::remainder(-gmst_rad(t), 2 * std::numbers::pi)).margin(1e-15));
  CHECK(r(2, 2) == 1.0);

  const PolarMotion pm{0.2, 0.35};
  const Eigen::Matrix3d w = ecef_from_teme(t, pm);
  CHECK((w * w.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-15);
  // The rotation pole (TEME's and PEF's z) in ECEF: x = xp, y = −yp (the IERS convention: yp towards 90° W).
  const Eigen::Vector3d pole = w * Eigen::Vector3d::UnitZ();
  CHECK(pole.x() == Approx(0.2 * arcsec).epsilon(1e-9));
  CHECK(pole.y() == Approx(-0.35 * arcsec).epsilon(1e-9));
  // At the surface that is a shift of a few metres, as the IERS figures say (0.35″ ≈ 11 m).
  const Eigen::Vector3d site = Eigen::Vector3d(0, 0, 6356752.3);
  CHECK((w * site - r * site).norm() == Approx(6356752.3 * std::hypot(0.2, 0.35) * arcsec).epsilon(1e-6));

  CHECK_THROWS_AS(validate(PolarMotion{1.5, 0}), hh::InputError);
  CHECK_THROWS_AS(validate(PolarMotion{0, std::nan("")}), hh::InputError);
  CHECK_NOTHROW(validate(PolarMotion{-0.6, 0.6}));
}
