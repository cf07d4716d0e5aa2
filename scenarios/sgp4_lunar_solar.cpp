// SPDX-License-Identifier: MIT
// SDP4's lunar and solar terms: each body's geometry relative to the orbit at the epoch, the long-period
// periodic coefficients and secular rates it causes, and the periodics at a time (Hoots & Roehrich 1980, the
// DEEP subroutine's lunar-solar parts; Vallado et al. 2006, their functions dscom, dsinit's first half and
// dpper, with Lyddane's modification below 0.2 rad of inclination).
#include <cmath>

#include "scenarios/sgp4.hpp"

namespace hh::scenarios::sgp4_detail {
namespace {

// The Sun's and Moon's constants (STR#3 DEEP): mean motions of their mean anomalies (rad/min), eccentricities,
// the solar and lunar perturbation coefficients, and the ecliptic's obliquity and the Sun's perigee as cosines
// and sines.
constexpr double kSunMeanMotion = 1.19459e-5, kSunEccentricity = 0.01675, kSunCoefficient = 2.9864797e-6;
constexpr double kMoonMeanMotion = 1.5835218e-4, kMoonEccentricity = 0.05490, kMoonCoefficient = 4.7968065e-7;
constexpr double kSinObliquity = 0.39785416, kCosObliquity = 0.91744867;
constexpr double kCosSunPerigee = 0.1945905, kSinSunPerigee = -0.98088458;

// A body's orbit as seen from the satellite's: cos and sin of its perigee argument (g), inclination (i) and
// node (h) on the satellite's reference, and its perturbation coefficient.
struct BodyOrientation {
  double cos_g, sin_g, cos_i, sin_i, cos_h, sin_h, coefficient;
};

// The satellite's orbit at the epoch, as the geometry needs it.
struct OrbitAngles {
  double sin_inc, cos_inc, sin_argp, cos_argp;
  double ecc, ecc_sq, beta_sq, beta;  // β² = 1 − e²
  double inverse_mean_motion;         // 1 / n0''
};

ThirdBodyGeometry geometry(const BodyOrientation& b, const OrbitAngles& o) {
  ThirdBodyGeometry r{};
  const double a1 = b.cos_g * b.cos_h + b.sin_g * b.cos_i * b.sin_h;
  const double a3 = -b.sin_g * b.cos_h + b.cos_g * b.cos_i * b.sin_h;
  const double a7 = -b.cos_g * b.sin_h + b.sin_g * b.cos_i * b.cos_h;
  const double a8 = b.sin_g * b.sin_i;
  const double a9 = b.sin_g * b.sin_h + b.cos_g * b.cos_i * b.cos_h;
  const double a10 = b.cos_g * b.sin_i;
  const double a2 = o.cos_inc * a7 + o.sin_inc * a8;
  const double a4 = o.cos_inc * a9 + o.sin_inc * a10;
  const double a5 = -o.sin_inc * a7 + o.cos_inc * a8;
  const double a6 = -o.sin_inc * a9 + o.cos_inc * a10;
  const double x1 = a1 * o.cos_argp + a2 * o.sin_argp;
  const double x2 = a3 * o.cos_argp + a4 * o.sin_argp;
  const double x3 = -a1 * o.sin_argp + a2 * o.cos_argp;
  const double x4 = -a3 * o.sin_argp + a4 * o.cos_argp;
  const double x5 = a5 * o.sin_argp;
  const double x6 = a6 * o.sin_argp;
  const double x7 = a5 * o.cos_argp;
  const double x8 = a6 * o.cos_argp;
  const double emsq = o.ecc_sq;
  r.z31 = 12.0 * x1 * x1 - 3.0 * x3 * x3;
  r.z32 = 24.0 * x1 * x2 - 6.0 * x3 * x4;
  r.z33 = 12.0 * x2 * x2 - 3.0 * x4 * x4;
  r.z1 = 3.0 * (a1 * a1 + a2 * a2) + r.z31 * emsq;
  r.z2 = 6.0 * (a1 * a3 + a2 * a4) + r.z32 * emsq;
  r.z3 = 3.0 * (a3 * a3 + a4 * a4) + r.z33 * emsq;
  r.z11 = -6.0 * a1 * a5 + emsq * (-24.0 * x1 * x7 - 6.0 * x3 * x5);
  r.z12 = -6.0 * (a1 * a6 + a3 * a5) + emsq * (-24.0 * (x2 * x7 + x1 * x8) - 6.0 * (x3 * x6 + x4 * x5));
  r.z13 = -6.0 * a3 * a6 + emsq * (-24.0 * x2 * x8 - 6.0 * x4 * x6);
  r.z21 = 6.0 * a2 * a5 + emsq * (24.0 * x1 * x5 - 6.0 * x3 * x7);
  r.z22 = 6.0 * (a4 * a5 + a2 * a6) + emsq * (24.0 * (x2 * x5 + x1 * x6) - 6.0 * (x4 * x7 + x3 * x8));
  r.z23 = 6.0 * a4 * a6 + emsq * (24.0 * x2 * x6 - 6.0 * x4 * x8);
  r.z1 = r.z1 + r.z1 + o.beta_sq * r.z31;
  r.z2 = r.z2 + r.z2 + o.beta_sq * r.z32;
  r.z3 = r.z3 + r.z3 + o.beta_sq * r.z33;
  r.s3 = b.coefficient * o.inverse_mean_motion;
  r.s2 = -0.5 * r.s3 / o.beta;
  r.s4 = r.s3 * o.beta;
  r.s1 = -15.0 * o.ecc * r.s4;
  r.s5 = x1 * x3 + x2 * x4;
  r.s6 = x2 * x3 + x1 * x4;
  r.s7 = x2 * x4 - x1 * x3;
  return r;
}

// The long-period periodic coefficients of one body of eccentricity `body_ecc`.
PeriodicCoefficients periodic_coefficients(const ThirdBodyGeometry& g, double body_ecc, double emsq) {
  PeriodicCoefficients p;
  p.e2 = 2.0 * g.s1 * g.s6;
  p.e3 = 2.0 * g.s1 * g.s7;
  p.i2 = 2.0 * g.s2 * g.z12;
  p.i3 = 2.0 * g.s2 * (g.z13 - g.z11);
  p.l2 = -2.0 * g.s3 * g.z2;
  p.l3 = -2.0 * g.s3 * (g.z3 - g.z1);
  p.l4 = -2.0 * g.s3 * (-21.0 - 9.0 * emsq) * body_ecc;
  p.gh2 = 2.0 * g.s4 * g.z32;
  p.gh3 = 2.0 * g.s4 * (g.z33 - g.z31);
  p.gh4 = -18.0 * g.s4 * body_ecc;
  p.h2 = -2.0 * g.s2 * g.z22;
  p.h3 = -2.0 * g.s2 * (g.z23 - g.z21);
  return p;
}

// One body's secular rates of e, i, M, ω + Ω and Ω (the last two before the division by sin i).
struct BodyRates {
  double e, i, m, gh, h;
};
BodyRates body_rates(const ThirdBodyGeometry& g, double body_mean_motion, double emsq) {
  return {g.s1 * body_mean_motion * g.s5, g.s2 * body_mean_motion * (g.z11 + g.z13),
          -body_mean_motion * g.s3 * (g.z1 + g.z3 - 14.0 - 6.0 * emsq),
          g.s4 * body_mean_motion * (g.z31 + g.z33 - 6.0), -body_mean_motion * g.s2 * (g.z21 + g.z23)};
}

LunarSolarRates lunar_solar_rates(const ThirdBodyGeometry& sun, const ThirdBodyGeometry& moon, double emsq,
                                  double inclination, double sin_inc, double cos_inc) {
  const BodyRates s = body_rates(sun, kSunMeanMotion, emsq);
  const BodyRates l = body_rates(moon, kMoonMeanMotion, emsq);
  // Within 3° of the equator the node is not defined: its rates are dropped (Vallado et al. 2006).
  const bool equatorial = inclination < 5.2359877e-2 || inclination > std::numbers::pi - 5.2359877e-2;
  double shs = equatorial ? 0.0 : s.h;
  const double shll = equatorial ? 0.0 : l.h;
  if (sin_inc != 0.0) shs = shs / sin_inc;
  LunarSolarRates r;
  r.dedt = s.e + l.e;
  r.didt = s.i + l.i;
  r.dmdt = s.m + l.m;
  r.domdt = s.gh - cos_inc * shs + l.gh;
  r.dnodt = shs;
  if (sin_inc != 0.0) {
    r.domdt = r.domdt - cos_inc / sin_inc * shll;
    r.dnodt = r.dnodt + shll / sin_inc;
  }
  return r;
}

// The periodics one body adds at time t: δe, δi, δM, δ(ω + Ω cos i)-like and δΩ sin i (STR#3 DEEP, "lunar-solar
// periodics").
struct BodyPeriodics {
  double e, i, l, gh, h;
};
BodyPeriodics body_periodics(const PeriodicCoefficients& c, double body_mean_motion, double body_ecc, double t_min) {
  const double zm = c.mean_anomaly_at_epoch + body_mean_motion * t_min;
  const double zf = zm + 2.0 * body_ecc * std::sin(zm);
  const double sinzf = std::sin(zf);
  const double f2 = 0.5 * sinzf * sinzf - 0.25;
  const double f3 = -0.5 * sinzf * std::cos(zf);
  return {c.e2 * f2 + c.e3 * f3, c.i2 * f2 + c.i3 * f3, c.l2 * f2 + c.l3 * f3 + c.l4 * sinzf,
          c.gh2 * f2 + c.gh3 * f3 + c.gh4 * sinzf, c.h2 * f2 + c.h3 * f3};
}

}  // namespace

DeepSpaceTerms init_deep_space(const MeanElements& mean, const NearEarthTerms& near, const Gravity& g) {
  DeepSpaceTerms d;
  const double e = mean.eccentricity;
  OrbitAngles o{};
  o.sin_inc = std::sin(mean.inclination);
  o.cos_inc = std::cos(mean.inclination);
  o.sin_argp = std::sin(mean.arg_perigee);
  o.cos_argp = std::cos(mean.arg_perigee);
  o.ecc = e;
  o.ecc_sq = e * e;
  o.beta_sq = 1.0 - o.ecc_sq;
  o.beta = std::sqrt(o.beta_sq);
  o.inverse_mean_motion = 1.0 / near.mean_motion;
  const double snodm = std::sin(mean.raan), cnodm = std::cos(mean.raan);

  // The Moon's node and the angles of its orbit at the epoch (days from 1900 January 0.5, as STR#3 counts).
  const double day = mean.epoch_days_since_1950 + 18261.5;
  const double xnodce = wrap_two_pi(4.5236020 - 9.2422029e-4 * day);
  const double stem = std::sin(xnodce), ctem = std::cos(xnodce);
  const double zcosil = 0.91375164 - 0.03568096 * ctem;
  const double zsinil = std::sqrt(1.0 - zcosil * zcosil);
  const double zsinhl = 0.089683511 * stem / zsinil;
  const double zcoshl = std::sqrt(1.0 - zsinhl * zsinhl);
  const double gam = 5.8351514 + 0.0019443680 * day;
  double zx = 0.39785416 * stem / zsinil;
  const double zy = zcoshl * ctem + 0.91744867 * zsinhl * stem;
  zx = std::atan2(zx, zy);
  zx = gam + zx - xnodce;

  const BodyOrientation sun{kCosSunPerigee, kSinSunPerigee, kCosObliquity,  kSinObliquity,
                            cnodm,          snodm,          kSunCoefficient};
  const BodyOrientation moon{
      std::cos(zx),    std::sin(zx), zcosil, zsinil, zcoshl * cnodm + zsinhl * snodm, snodm * zcoshl - cnodm * zsinhl,
      kMoonCoefficient};
  const ThirdBodyGeometry sun_geometry = geometry(sun, o);
  const ThirdBodyGeometry moon_geometry = geometry(moon, o);

  d.sun = periodic_coefficients(sun_geometry, kSunEccentricity, o.ecc_sq);
  d.moon = periodic_coefficients(moon_geometry, kMoonEccentricity, o.ecc_sq);
  d.moon.mean_anomaly_at_epoch = wrap_two_pi(4.7199672 + 0.22997150 * day - gam);
  d.sun.mean_anomaly_at_epoch = wrap_two_pi(6.2565837 + 0.017201977 * day);
  d.rates = lunar_solar_rates(sun_geometry, moon_geometry, o.ecc_sq, mean.inclination, o.sin_inc, o.cos_inc);
  d.resonance = init_resonance(mean, near, g, d.rates);
  return d;
}

void add_lunar_solar_periodics(const DeepSpaceTerms& terms, double t_min, Elements& e) {
  const BodyPeriodics s = body_periodics(terms.sun, kSunMeanMotion, kSunEccentricity, t_min);
  const BodyPeriodics l = body_periodics(terms.moon, kMoonMeanMotion, kMoonEccentricity, t_min);
  const double pe = s.e + l.e, pinc = s.i + l.i, pl = s.l + l.l;
  double pgh = s.gh + l.gh, ph = s.h + l.h;
  e.inclination = e.inclination + pinc;
  e.eccentricity = e.eccentricity + pe;
  const double sinip = std::sin(e.inclination), cosip = std::cos(e.inclination);
  if (e.inclination >= 0.2) {
    ph = ph / sinip;
    pgh = pgh - cosip * ph;
    e.arg_perigee = e.arg_perigee + pgh;
    e.raan = e.raan + ph;
    e.mean_anomaly = e.mean_anomaly + pl;
    return;
  }
  // Lyddane's modification: near the equator the node is perturbed through the components of the orbit normal
  // (sin i sin Ω, sin i cos Ω), and the longitude is kept on the node's branch.
  const double sinop = std::sin(e.raan), cosop = std::cos(e.raan);
  double alfdp = sinip * sinop, betdp = sinip * cosop;
  const double dalf = ph * cosop + pinc * cosip * sinop;
  const double dbet = -ph * sinop + pinc * cosip * cosop;
  alfdp = alfdp + dalf;
  betdp = betdp + dbet;
  const double nodep = std::fmod(e.raan, kTwoPi);  // sign kept: the branch test below compares with it
  const double xls = e.mean_anomaly + e.arg_perigee + pl + pgh + (cosip - pinc * sinip) * nodep;
  double node = std::atan2(alfdp, betdp);
  if (std::fabs(nodep - node) > std::numbers::pi) node = node < nodep ? node + kTwoPi : node - kTwoPi;
  e.mean_anomaly = e.mean_anomaly + pl;
  e.raan = node;
  e.arg_perigee = xls - e.mean_anomaly - cosip * node;
}

}  // namespace hh::scenarios::sgp4_detail
