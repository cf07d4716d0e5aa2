// SPDX-License-Identifier: MIT
#pragma once
// The pieces of SGP4 (scenarios/sgp4.hpp) between its source files: the constants, the mean elements in the
// theory's units, and the coefficients initialisation computes for the propagation. Symbols follow Hoots &
// Roehrich (Spacetrack Report #3, 1980) and the variable names of Vallado et al. (AIAA 2006-6753), so that each
// line can be checked against them: Earth radii (er) and minutes (min) throughout, angles in radians.
#include <numbers>

namespace hh::scenarios::sgp4_detail {

inline constexpr double kTwoPi = 2 * std::numbers::pi;

// WGS72, the constants the element sets are fitted with (Vallado et al. 2006, "wgs72" of their code).
struct Gravity {
  double mu_km3_s2;
  double radius_km;    // one Earth radius: the unit of length
  double xke_per_min;  // sqrt(μ / radius³) in 1/min: the unit of time is 1/xke min
  double j2, j3, j4;
  double j3_over_j2;
};
[[nodiscard]] const Gravity& wgs72();

// An angle reduced to [0, 2π).
[[nodiscard]] double wrap_two_pi(double angle_rad);

// The element set in the theory's units.
struct MeanElements {
  double epoch_days_since_1950 = 0;  // from 1950 January 0.0 UT (Julian date − 2433281.5)
  double bstar = 0;                  // 1/er
  double eccentricity = 0;
  double inclination = 0;
  double raan = 0;
  double arg_perigee = 0;
  double mean_anomaly = 0;
  double mean_motion_kozai = 0;  // rad/min, as the TLE gives it (Kozai's mean motion)
};

// What initialisation computes for the near-Earth theory (and the deep-space one shares).
struct NearEarthTerms {
  double mean_motion = 0;  // Brouwer's mean motion n0'' recovered from Kozai's (rad/min)
  double gmst_at_epoch_rad = 0;
  bool simplified_drag = false;  // perigee below 220 km (and every deep-space orbit): the drag series stops at C1
  double eta = 0;                // η = a0'' e0 ξ
  double c1 = 0, c4 = 0, c5 = 0;
  double d2 = 0, d3 = 0, d4 = 0;
  double t2cof = 0, t3cof = 0, t4cof = 0, t5cof = 0;  // the coefficients of the mean longitude's drag series
  double mdot = 0, argpdot = 0, nodedot = 0;          // secular rates of M, ω, Ω by J2 and J4 (rad/min)
  double omgcof = 0, xmcof = 0, nodecf = 0;           // drag terms of ω, M and Ω
  double delmo = 0, sinmao = 0;                       // (1 + η cos M0)³ and sin M0
  double con41 = 0, x1mth2 = 0, x7thm1 = 0;           // 3cos²i − 1, 1 − cos²i, 7cos²i − 1
  double aycof = 0, xlcof = 0;                        // the J3 long-period terms' coefficients
};

// Long-period periodic coefficients of one perturbing body (Vallado's se2 ... sh3 for the Sun, ee2 ... xh3 for
// the Moon): of the eccentricity (e2, e3), inclination (i2, i3), mean anomaly (l2, l3, l4), argument of perigee
// plus node (gh2, gh3, gh4) and node (h2, h3), and the body's mean anomaly at the epoch.
struct PeriodicCoefficients {
  double e2 = 0, e3 = 0, i2 = 0, i3 = 0, l2 = 0, l3 = 0, l4 = 0, gh2 = 0, gh3 = 0, gh4 = 0, h2 = 0, h3 = 0;
  double mean_anomaly_at_epoch = 0;  // zmos (Sun), zmol (Moon)
};

// The secular rates the Sun and Moon add (rad/min; de/dt per min).
struct LunarSolarRates {
  double dedt = 0, didt = 0, dmdt = 0, domdt = 0, dnodt = 0;
};

// Geopotential resonance: 24-hour orbits (synchronous) and 12-hour orbits of e ≥ 0.5 (half-day).
enum class Resonance { none, synchronous, half_day };

struct ResonanceTerms {
  Resonance kind = Resonance::none;
  double d2201 = 0, d2211 = 0, d3210 = 0, d3222 = 0, d4410 = 0;  // half-day coefficients
  double d4422 = 0, d5220 = 0, d5232 = 0, d5421 = 0, d5433 = 0;
  double del1 = 0, del2 = 0, del3 = 0;  // synchronous coefficients
  double xfact = 0;                     // the rate the resonant longitude drifts at, beside the mean motion
  double xlamo = 0;                     // the resonant longitude at the epoch
};

// One body's geometry relative to the orbit at the epoch (the loop of Vallado's dscom: s1 ... s7 and z1 ... z33;
// ss1 ... and sz1 ... for the Sun).
struct ThirdBodyGeometry {
  double s1, s2, s3, s4, s5, s6, s7;
  double z1, z2, z3, z11, z12, z13, z21, z22, z23, z31, z32, z33;
};

struct DeepSpaceTerms {
  PeriodicCoefficients sun, moon;
  LunarSolarRates rates;
  ResonanceTerms resonance;
};

// The mean elements a state is built from, as they change with time.
struct Elements {
  double eccentricity, inclination, raan, arg_perigee, mean_anomaly;
};

// Deep-space initialisation (Vallado's dscom and dsinit): the lunar-solar coefficients and rates, and the
// resonance terms.
[[nodiscard]] DeepSpaceTerms init_deep_space(const MeanElements& mean, const NearEarthTerms& near, const Gravity& g);

// The resonance terms (the second half of Vallado's dsinit), from the Moon's and Sun's secular rates.
[[nodiscard]] ResonanceTerms init_resonance(const MeanElements& mean, const NearEarthTerms& near, const Gravity& g,
                                            const LunarSolarRates& rates);

// The lunar-solar long-period periodics added to `e` at `t_min` (Vallado's dpper, with Lyddane's form below
// 0.2 rad of inclination).
void add_lunar_solar_periodics(const DeepSpaceTerms& terms, double t_min, Elements& e);

// The deep-space secular rates and, for a resonant orbit, the integrated mean motion and longitude (Vallado's
// dspace): updates `e` (secular part) and returns the mean motion at `t_min`.
[[nodiscard]] double apply_deep_space_secular(const DeepSpaceTerms& terms, const MeanElements& mean,
                                              const NearEarthTerms& near, double t_min, Elements& e);

}  // namespace hh::scenarios::sgp4_detail
