// SPDX-License-Identifier: MIT
#pragma once
// The Earth's orientation as the orbit field generator takes it: from the inertial frame of date the propagators
// give (SGP4's TEME, the true equator and mean equinox; the Kepler propagator's equator and equinox of date) to
// the Earth-fixed frame (ECEF, WGS84 axes) the geomagnetic model is evaluated in.
//
//   r_PEF = R3(θ) · r_TEME        θ: Greenwich mean sidereal time, IAU 1982 (Vallado's gstime), UT1 = UTC
//   r_ECEF = Wᵀ · r_PEF           W: polar motion (xp, yp), Vallado's 1980-convention matrix:
//       W = [ cos xp          0        −sin xp        ]
//           [ sin xp sin yp   cos yp    cos xp sin yp ]
//           [ sin xp cos yp  −sin yp    cos xp cos yp ]
// R3(θ) is the rotation of the axes by θ about z. This is Vallado's teme2ecef (Vallado et al. 2006, and
// Fundamentals of Astrodynamics, 4th ed., §3.7), the transformation every SGP4 user is told to use: the equation of
// the equinoxes is not applied, since TEME's x axis is the mean equinox. Polar motion (≤ 0.5″, ≤ 15 m at the
// surface) is zero unless given (IERS Bulletin A publishes xp, yp daily); UT1 − UTC (< 0.9 s, ≤ 0.4 km along
// the orbit's ground track) is neglected.
#include <chrono>

#include <Eigen/Core>

namespace hh::scenarios {

// Greenwich mean sidereal time, IAU 1982, in [0, 2π): Vallado's eq. 3-45 in seconds of time,
// `ut1_days_since_j2000` from 2000-01-01T12:00 UT1.
[[nodiscard]] double gmst_iau82_rad(double ut1_days_since_j2000);

// The same at a UTC instant (UT1 = UTC), the days from J2000 taken from the instant's nanoseconds.
[[nodiscard]] double gmst_rad(std::chrono::system_clock::time_point utc);

// Polar motion: the pole's offset from the Earth-fixed z axis, in arcseconds, as IERS Bulletin A gives it.
struct PolarMotion {
  double xp_arcsec = 0;
  double yp_arcsec = 0;
};

// Throws hh::InputError when a component is not finite or beyond ±1″ (the pole wanders within about 0.6″).
void validate(const PolarMotion& polar_motion);

// The rotation taking TEME (or ECI of date) vectors into ECEF at `utc`: Wᵀ · R3(θ).
[[nodiscard]] Eigen::Matrix3d ecef_from_teme(std::chrono::system_clock::time_point utc,
                                             const PolarMotion& polar_motion = {});

}  // namespace hh::scenarios
