// SPDX-License-Identifier: MIT
// SDP4's geopotential resonance and deep-space secular terms: for 24-hour (synchronous) orbits and 12-hour orbits
// of eccentricity ≥ 0.5 (half-day, Molniya-like), the tesseral harmonics J22, J32, J44, J52, J54 (and J31, J33
// for the synchronous case) resonate with the Earth's rotation; their effect on the mean motion and the mean
// longitude is integrated in 720-minute Euler-Maclaurin steps from the epoch (Hoots & Roehrich 1980, the DEEP
// subroutine's resonance parts; Vallado et al. 2006, their functions dsinit's second half and dspace).
#include <cmath>

#include "scenarios/sgp4.hpp"

namespace hh::scenarios::sgp4_detail {
namespace {

// The Earth's rotation rate (rad/min; 7.29211514668855e-5 rad/s), as SDP4 takes it.
constexpr double kEarthRate = 4.37526908801129966e-3;
// The integrator's step (min) and half its square.
constexpr double kStep = 720.0, kHalfStepSquared = 259200.0;

// The half-day resonance's G(e) functions (STR#3 DEEP), polynomial fits in the eccentricity.
struct HalfDayG {
  double g201, g211, g310, g322, g410, g422, g520, g521, g532, g533;
};
HalfDayG half_day_g(double em) {
  const double emsq = em * em, eoc = em * emsq;
  HalfDayG g{};
  g.g201 = -0.306 - (em - 0.64) * 0.440;
  if (em <= 0.65) {
    g.g211 = 3.616 - 13.2470 * em + 16.2900 * emsq;
    g.g310 = -19.302 + 117.3900 * em - 228.4190 * emsq + 156.5910 * eoc;
    g.g322 = -18.9068 + 109.7927 * em - 214.6334 * emsq + 146.5816 * eoc;
    g.g410 = -41.122 + 242.6940 * em - 471.0940 * emsq + 313.9530 * eoc;
    g.g422 = -146.407 + 841.8800 * em - 1629.014 * emsq + 1083.4350 * eoc;
    g.g520 = -532.114 + 3017.977 * em - 5740.032 * emsq + 3708.2760 * eoc;
  } else {
    g.g211 = -72.099 + 331.819 * em - 508.738 * emsq + 266.724 * eoc;
    g.g310 = -346.844 + 1582.851 * em - 2415.925 * emsq + 1246.113 * eoc;
    g.g322 = -342.585 + 1554.908 * em - 2366.899 * emsq + 1215.972 * eoc;
    g.g410 = -1052.797 + 4758.686 * em - 7193.992 * emsq + 3651.957 * eoc;
    g.g422 = -3581.690 + 16178.110 * em - 24462.770 * emsq + 12422.520 * eoc;
    g.g520 = em > 0.715 ? -5149.66 + 29936.92 * em - 54087.36 * emsq + 31324.56 * eoc
                        : 1464.74 - 4664.75 * em + 3763.64 * emsq;
  }
  if (em < 0.7) {
    g.g533 = -919.22770 + 4988.6100 * em - 9064.7700 * emsq + 5542.21 * eoc;
    g.g521 = -822.71072 + 4568.6173 * em - 8491.4146 * emsq + 5337.524 * eoc;
    g.g532 = -853.66600 + 4690.2500 * em - 8624.7700 * emsq + 5341.4 * eoc;
  } else {
    g.g533 = -37995.780 + 161616.52 * em - 229838.20 * emsq + 109377.94 * eoc;
    g.g521 = -51752.104 + 218913.95 * em - 309468.16 * emsq + 146349.42 * eoc;
    g.g532 = -40023.880 + 170470.89 * em - 242699.48 * emsq + 115605.82 * eoc;
  }
  return g;
}

void init_half_day(ResonanceTerms& r, const MeanElements& m, const NearEarthTerms& near, const LunarSolarRates& rates,
                   double aonv, double theta) {
  const double cosim = std::cos(m.inclination), sinim = std::sin(m.inclination);
  const double cosisq = cosim * cosim;
  const HalfDayG g = half_day_g(m.eccentricity);
  // The inclination functions F(i) of the resonant harmonics.
  const double sini2 = sinim * sinim;
  const double f220 = 0.75 * (1.0 + 2.0 * cosim + cosisq);
  const double f221 = 1.5 * sini2;
  const double f321 = 1.875 * sinim * (1.0 - 2.0 * cosim - 3.0 * cosisq);
  const double f322 = -1.875 * sinim * (1.0 + 2.0 * cosim - 3.0 * cosisq);
  const double f441 = 35.0 * sini2 * f220;
  const double f442 = 39.3750 * sini2 * sini2;
  const double f522 = 9.84375 * sinim *
                      (sini2 * (1.0 - 2.0 * cosim - 5.0 * cosisq) + 0.33333333 * (-2.0 + 4.0 * cosim + 6.0 * cosisq));
  const double f523 = sinim * (4.92187512 * sini2 * (-2.0 - 4.0 * cosim + 10.0 * cosisq) +
                               6.56250012 * (1.0 + 2.0 * cosim - 3.0 * cosisq));
  const double f542 = 29.53125 * sinim * (2.0 - 8.0 * cosim + cosisq * (-12.0 + 8.0 * cosim + 10.0 * cosisq));
  const double f543 = 29.53125 * sinim * (-2.0 - 8.0 * cosim + cosisq * (12.0 + 8.0 * cosim - 10.0 * cosisq));
  // The harmonics' strengths (STR#3: root22 ... root54).
  constexpr double root22 = 1.7891679e-6, root32 = 3.7393792e-7, root44 = 7.3636953e-9, root52 = 1.1428639e-7,
                   root54 = 2.1765803e-9;
  const double nm = near.mean_motion;
  const double xno2 = nm * nm;
  const double ainv2 = aonv * aonv;
  double temp1 = 3.0 * xno2 * ainv2;
  double temp = temp1 * root22;
  r.d2201 = temp * f220 * g.g201;
  r.d2211 = temp * f221 * g.g211;
  temp1 = temp1 * aonv;
  temp = temp1 * root32;
  r.d3210 = temp * f321 * g.g310;
  r.d3222 = temp * f322 * g.g322;
  temp1 = temp1 * aonv;
  temp = 2.0 * temp1 * root44;
  r.d4410 = temp * f441 * g.g410;
  r.d4422 = temp * f442 * g.g422;
  temp1 = temp1 * aonv;
  temp = temp1 * root52;
  r.d5220 = temp * f522 * g.g520;
  r.d5232 = temp * f523 * g.g532;
  temp = 2.0 * temp1 * root54;
  r.d5421 = temp * f542 * g.g521;
  r.d5433 = temp * f543 * g.g533;
  r.xlamo = wrap_two_pi(m.mean_anomaly + m.raan + m.raan - theta - theta);
  r.xfact = near.mdot + rates.dmdt + 2.0 * (near.nodedot + rates.dnodt - kEarthRate) - near.mean_motion;
}

void init_synchronous(ResonanceTerms& r, const MeanElements& m, const NearEarthTerms& near,
                      const LunarSolarRates& rates, double aonv, double theta) {
  const double cosim = std::cos(m.inclination), sinim = std::sin(m.inclination);
  const double emsq = m.eccentricity * m.eccentricity;
  constexpr double q22 = 1.7891679e-6, q31 = 2.1460748e-6, q33 = 2.2123015e-7;
  const double g200 = 1.0 + emsq * (-2.5 + 0.8125 * emsq);
  const double g310 = 1.0 + 2.0 * emsq;
  const double g300 = 1.0 + emsq * (-6.0 + 6.60937 * emsq);
  const double f220 = 0.75 * (1.0 + cosim) * (1.0 + cosim);
  const double f311 = 0.9375 * sinim * sinim * (1.0 + 3.0 * cosim) - 0.75 * (1.0 + cosim);
  double f330 = 1.0 + cosim;
  f330 = 1.875 * f330 * f330 * f330;
  const double nm = near.mean_motion;
  r.del1 = 3.0 * nm * nm * aonv * aonv;
  r.del2 = 2.0 * r.del1 * f220 * g200 * q22;
  r.del3 = 3.0 * r.del1 * f330 * g300 * q33 * aonv;
  r.del1 = r.del1 * f311 * g310 * q31 * aonv;
  r.xlamo = wrap_two_pi(m.mean_anomaly + m.raan + m.arg_perigee - theta);
  const double xpidot = near.argpdot + near.nodedot;
  r.xfact = near.mdot + xpidot - kEarthRate + rates.dmdt + rates.domdt + rates.dnodt - near.mean_motion;
}

// d(mean motion)/dt and its derivative times the longitude's rate, at the resonant longitude `xli` and mean
// motion `xni`, `atime` minutes after the epoch.
struct Derivatives {
  double xndt, xldot, xnddt;
};
Derivatives derivatives(const ResonanceTerms& r, const MeanElements& m, const NearEarthTerms& near, double xli,
                        double xni, double atime) {
  Derivatives d{};
  d.xldot = xni + r.xfact;
  if (r.kind == Resonance::synchronous) {
    constexpr double fasx2 = 0.13130908, fasx4 = 2.8843198, fasx6 = 0.37448087;
    d.xndt = r.del1 * std::sin(xli - fasx2) + r.del2 * std::sin(2.0 * (xli - fasx4)) +
             r.del3 * std::sin(3.0 * (xli - fasx6));
    d.xnddt = r.del1 * std::cos(xli - fasx2) + 2.0 * r.del2 * std::cos(2.0 * (xli - fasx4)) +
              3.0 * r.del3 * std::cos(3.0 * (xli - fasx6));
  } else {
    constexpr double g22 = 5.7686396, g32 = 0.95240898, g44 = 1.8014998, g52 = 1.0508330, g54 = 4.4108898;
    const double xomi = m.arg_perigee + near.argpdot * atime;
    const double x2omi = xomi + xomi, x2li = xli + xli;
    d.xndt = r.d2201 * std::sin(x2omi + xli - g22) + r.d2211 * std::sin(xli - g22) +
             r.d3210 * std::sin(xomi + xli - g32) + r.d3222 * std::sin(-xomi + xli - g32) +
             r.d4410 * std::sin(x2omi + x2li - g44) + r.d4422 * std::sin(x2li - g44) +
             r.d5220 * std::sin(xomi + xli - g52) + r.d5232 * std::sin(-xomi + xli - g52) +
             r.d5421 * std::sin(xomi + x2li - g54) + r.d5433 * std::sin(-xomi + x2li - g54);
    d.xnddt = r.d2201 * std::cos(x2omi + xli - g22) + r.d2211 * std::cos(xli - g22) +
              r.d3210 * std::cos(xomi + xli - g32) + r.d3222 * std::cos(-xomi + xli - g32) +
              r.d5220 * std::cos(xomi + xli - g52) + r.d5232 * std::cos(-xomi + xli - g52) +
              2.0 * (r.d4410 * std::cos(x2omi + x2li - g44) + r.d4422 * std::cos(x2li - g44) +
                     r.d5421 * std::cos(xomi + x2li - g54) + r.d5433 * std::cos(-xomi + x2li - g54));
  }
  d.xnddt = d.xnddt * d.xldot;
  return d;
}

}  // namespace

ResonanceTerms init_resonance(const MeanElements& m, const NearEarthTerms& near, const Gravity& g,
                              const LunarSolarRates& rates) {
  ResonanceTerms r;
  const double nm = near.mean_motion;
  // Synchronous: n0'' between 0.8 and 1.2 rev/day; half-day: between 1.893 and 2.117 rev/day with e ≥ 0.5.
  if (0.0034906585 < nm && nm < 0.0052359877) r.kind = Resonance::synchronous;
  if (8.26e-3 <= nm && nm <= 9.24e-3 && m.eccentricity >= 0.5) r.kind = Resonance::half_day;
  if (r.kind == Resonance::none) return r;
  const double theta = wrap_two_pi(near.gmst_at_epoch_rad);
  const double aonv = std::pow(nm / g.xke_per_min, 2.0 / 3.0);
  if (r.kind == Resonance::half_day)
    init_half_day(r, m, near, rates, aonv, theta);
  else
    init_synchronous(r, m, near, rates, aonv, theta);
  return r;
}

double apply_deep_space_secular(const DeepSpaceTerms& terms, const MeanElements& m, const NearEarthTerms& near,
                                double t, Elements& e) {
  const LunarSolarRates& s = terms.rates;
  e.eccentricity = e.eccentricity + s.dedt * t;
  e.inclination = e.inclination + s.didt * t;
  e.arg_perigee = e.arg_perigee + s.domdt * t;
  e.raan = e.raan + s.dnodt * t;
  e.mean_anomaly = e.mean_anomaly + s.dmdt * t;
  const ResonanceTerms& r = terms.resonance;
  if (r.kind == Resonance::none) return near.mean_motion;

  // Euler-Maclaurin integration of the resonant longitude and mean motion from the epoch, in 720-min steps
  // towards t, then a second-order step over the rest.
  const double theta = wrap_two_pi(near.gmst_at_epoch_rad + t * kEarthRate);
  const double delt = t > 0.0 ? kStep : -kStep;
  double atime = 0.0, xni = near.mean_motion, xli = r.xlamo;
  Derivatives d = derivatives(r, m, near, xli, xni, atime);
  while (std::fabs(t - atime) >= kStep) {
    xli = xli + d.xldot * delt + d.xndt * kHalfStepSquared;
    xni = xni + d.xndt * delt + d.xnddt * kHalfStepSquared;
    atime = atime + delt;
    d = derivatives(r, m, near, xli, xni, atime);
  }
  const double ft = t - atime;
  const double nm = xni + d.xndt * ft + d.xnddt * ft * ft * 0.5;
  const double xl = xli + d.xldot * ft + d.xndt * ft * ft * 0.5;
  e.mean_anomaly =
      r.kind == Resonance::synchronous ? xl - e.raan - e.arg_perigee + theta : xl - 2.0 * e.raan + 2.0 * theta;
  const double dndt = nm - near.mean_motion;
  return near.mean_motion + dndt;
}

}  // namespace hh::scenarios::sgp4_detail
