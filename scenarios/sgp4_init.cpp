// SPDX-License-Identifier: MIT
// SGP4's initialisation: the element set in the theory's units, Brouwer's mean motion and semi-major axis
// recovered from the TLE's Kozai mean motion, and the secular and drag coefficients (Hoots & Roehrich 1980,
// SGP4 §6; Vallado et al. 2006, their functions initl and sgp4init, "improved" mode).
#include <cmath>

#include "scenarios/earth_rotation.hpp"
#include "scenarios/sgp4.hpp"

namespace hh::scenarios {
namespace sgp4_detail {

const Gravity& wgs72() {
  static const Gravity g = [] {
    Gravity w{};
    w.mu_km3_s2 = 398600.8;
    w.radius_km = 6378.135;
    w.xke_per_min = 60.0 / std::sqrt(w.radius_km * w.radius_km * w.radius_km / w.mu_km3_s2);
    w.j2 = 0.001082616;
    w.j3 = -0.00000253881;
    w.j4 = -0.00000165597;
    w.j3_over_j2 = w.j3 / w.j2;
    return w;
  }();
  return g;
}

double wrap_two_pi(double angle_rad) {
  const double r = std::fmod(angle_rad, kTwoPi);
  return r < 0 ? r + kTwoPi : r;
}

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kMinutesPerDayPerRadian = 1440.0 / kTwoPi;  // rev/day → rad/min

// The epoch as python-sgp4's twoline2rv (after Vallado's) computes it: the day of the year split into month,
// day and a time rounded to the microsecond, then the Julian date — so that the GMST at the epoch, which the
// deep-space resonance terms refer to, is the reference's to the last bit.
double epoch_days_since_1950(int year, double day_of_year) {
  const double whole = std::floor(day_of_year);
  double fraction = day_of_year - whole;
  const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
  static constexpr int month_days[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  int day = static_cast<int>(whole), month = 1;
  while (month <= 12) {
    const int length = month_days[month - 1] + (month == 2 && leap ? 1 : 0);
    if (day <= length) break;
    day -= length;
    ++month;
  }
  if (month == 13) {  // day 366 of a common year: 32 December, as the reference keeps it
    month = 12;
    day += 31;
  }
  fraction += 0.5 / 86400e6;
  // Whole minutes and hours as Python's divmod takes them (the reference's own arithmetic).
  double second = fraction * 86400.0;
  const double minute_total = second - std::fmod(second, 60.0);
  second = std::fmod(second, 60.0);
  const double minutes = std::round(minute_total / 60.0);
  const double minute = std::fmod(minutes, 60.0);
  const double hour = std::round((minutes - minute) / 60.0);
  second = std::trunc(second * 1e6) / 1e6;
  const double y = year, m = month;
  const double julian_date = 367.0 * y - std::floor(7.0 * (y + std::floor((m + 9.0) / 12.0)) * 0.25) +
                             std::floor(275.0 * m / 9.0) + day + 1721013.5 +
                             ((second / 60.0 + minute) / 60.0 + hour) / 24.0;
  return julian_date - 2433281.5;
}

MeanElements mean_elements(const Tle& t) {
  MeanElements m;
  m.epoch_days_since_1950 = epoch_days_since_1950(t.epoch_year, t.epoch_day_of_year);
  m.bstar = t.bstar_per_earth_radius;
  m.eccentricity = t.eccentricity;
  m.inclination = t.inclination_deg * kDeg;
  m.raan = t.raan_deg * kDeg;
  m.arg_perigee = t.arg_perigee_deg * kDeg;
  m.mean_anomaly = t.mean_anomaly_deg * kDeg;
  m.mean_motion_kozai = t.mean_motion_rev_day / kMinutesPerDayPerRadian;
  return m;
}

// What the higher drag terms need of the near-Earth initialisation.
struct DragGeometry {
  double semi_major_axis_er;  // Brouwer's a0''
  double s4_er;               // the density parameter s (perigee-adjusted)
  double xi;                  // ξ = 1 / (a0'' − s)
};

// The near-Earth coefficients; the quantities below are Brouwer's (a0'', n0'').
NearEarthTerms init_near_earth(const MeanElements& m, const Gravity& g, DragGeometry& drag) {
  NearEarthTerms n;
  const double e = m.eccentricity;
  const double x2o3 = 2.0 / 3.0;
  const double eccsq = e * e;
  const double omeosq = 1.0 - eccsq;  // β0²
  const double rteosq = std::sqrt(omeosq);
  const double cosio = std::cos(m.inclination), sinio = std::sin(m.inclination);
  const double cosio2 = cosio * cosio;

  // Kozai's mean motion to Brouwer's: a1 from n0, δ1, a0, δ0, n0'' = n0 / (1 + δ0) (STR#3 §6, first equations).
  const double ak = std::pow(g.xke_per_min / m.mean_motion_kozai, x2o3);
  const double d1 = 0.75 * g.j2 * (3.0 * cosio2 - 1.0) / (rteosq * omeosq);
  double del = d1 / (ak * ak);
  const double adel = ak * (1.0 - del * del - del * (1.0 / 3.0 + 134.0 * del * del / 81.0));
  del = d1 / (adel * adel);
  n.mean_motion = m.mean_motion_kozai / (1.0 + del);
  const double ao = std::pow(g.xke_per_min / n.mean_motion, x2o3);
  const double po = ao * omeosq;
  const double con42 = 1.0 - 5.0 * cosio2;
  n.con41 = -con42 - cosio2 - cosio2;
  const double posq = po * po;
  const double rp = ao * (1.0 - e);
  // Vallado's "improved" mode: the GMST of the epoch by the IAU 1982 formula, from the epoch's Julian date.
  n.gmst_at_epoch_rad = gmst_iau82_rad((m.epoch_days_since_1950 + 2433281.5) - 2451545.0);

  // The atmosphere's density parameter s and (q0 − s)⁴, adjusted for a perigee below 156 km (STR#3 §6).
  const double ss = 78.0 / g.radius_km + 1.0;
  const double qzms2ttemp = (120.0 - 78.0) / g.radius_km;
  const double qzms2t = qzms2ttemp * qzms2ttemp * qzms2ttemp * qzms2ttemp;
  n.simplified_drag = rp < 220.0 / g.radius_km + 1.0;
  double sfour = ss, qzms24 = qzms2t;
  const double perige_km = (rp - 1.0) * g.radius_km;
  if (perige_km < 156.0) {
    sfour = perige_km < 98.0 ? 20.0 : perige_km - 78.0;
    const double qzms24temp = (120.0 - sfour) / g.radius_km;
    qzms24 = qzms24temp * qzms24temp * qzms24temp * qzms24temp;
    sfour = sfour / g.radius_km + 1.0;
  }
  const double pinvsq = 1.0 / posq;
  const double tsi = 1.0 / (ao - sfour);  // ξ
  n.eta = ao * e * tsi;
  const double etasq = n.eta * n.eta, eeta = e * n.eta;
  const double psisq = std::fabs(1.0 - etasq);
  const double coef = qzms24 * std::pow(tsi, 4.0);
  const double coef1 = coef / std::pow(psisq, 3.5);
  // The drag coefficients C2, C1, C3, C4, C5 (STR#3 §6).
  const double cc2 = coef1 * n.mean_motion *
                     (ao * (1.0 + 1.5 * etasq + eeta * (4.0 + etasq)) +
                      0.375 * g.j2 * tsi / psisq * n.con41 * (8.0 + 3.0 * etasq * (8.0 + etasq)));
  n.c1 = m.bstar * cc2;
  const double cc3 = e > 1.0e-4 ? -2.0 * coef * tsi * g.j3_over_j2 * n.mean_motion * sinio / e : 0.0;
  n.x1mth2 = 1.0 - cosio2;
  n.c4 = 2.0 * n.mean_motion * coef1 * ao * omeosq *
         (n.eta * (2.0 + 0.5 * etasq) + e * (0.5 + 2.0 * etasq) -
          g.j2 * tsi / (ao * psisq) *
              (-3.0 * n.con41 * (1.0 - 2.0 * eeta + etasq * (1.5 - 0.5 * eeta)) +
               0.75 * n.x1mth2 * (2.0 * etasq - eeta * (1.0 + etasq)) * std::cos(2.0 * m.arg_perigee)));
  n.c5 = 2.0 * coef1 * ao * omeosq * (1.0 + 2.75 * (etasq + eeta) + eeta * etasq);

  // Secular rates of M, ω and Ω by J2 (to second order) and J4.
  const double cosio4 = cosio2 * cosio2;
  const double temp1 = 1.5 * g.j2 * pinvsq * n.mean_motion;
  const double temp2 = 0.5 * temp1 * g.j2 * pinvsq;
  const double temp3 = -0.46875 * g.j4 * pinvsq * pinvsq * n.mean_motion;
  n.mdot = n.mean_motion + 0.5 * temp1 * rteosq * n.con41 +
           0.0625 * temp2 * rteosq * (13.0 - 78.0 * cosio2 + 137.0 * cosio4);
  n.argpdot = -0.5 * temp1 * con42 + 0.0625 * temp2 * (7.0 - 114.0 * cosio2 + 395.0 * cosio4) +
              temp3 * (3.0 - 36.0 * cosio2 + 49.0 * cosio4);
  const double xhdot1 = -temp1 * cosio;
  n.nodedot = xhdot1 + (0.5 * temp2 * (4.0 - 19.0 * cosio2) + 2.0 * temp3 * (3.0 - 7.0 * cosio2)) * cosio;
  n.omgcof = m.bstar * cc3 * std::cos(m.arg_perigee);
  n.xmcof = e > 1.0e-4 ? -x2o3 * coef * m.bstar / eeta : 0.0;
  n.nodecf = 3.5 * omeosq * xhdot1 * n.c1;
  n.t2cof = 1.5 * n.c1;
  // J3's long-period terms; 1 + cos i is kept from zero for an inclination of 180°.
  const double one_plus_cos = std::fabs(cosio + 1.0) > 1.5e-12 ? 1.0 + cosio : 1.5e-12;
  n.xlcof = -0.25 * g.j3_over_j2 * sinio * (3.0 + 5.0 * cosio) / one_plus_cos;
  n.aycof = -0.5 * g.j3_over_j2 * sinio;
  const double delmotemp = 1.0 + n.eta * std::cos(m.mean_anomaly);
  n.delmo = delmotemp * delmotemp * delmotemp;
  n.sinmao = std::sin(m.mean_anomaly);
  n.x7thm1 = 7.0 * cosio2 - 1.0;

  drag = {ao, sfour, tsi};
  return n;
}

// The higher drag terms D2, D3, D4 and the mean longitude's series (not for a simplified-drag orbit).
void init_full_drag(NearEarthTerms& n, const DragGeometry& drag) {
  const double ao = drag.semi_major_axis_er, sfour = drag.s4_er, tsi = drag.xi;
  const double cc1sq = n.c1 * n.c1;
  n.d2 = 4.0 * ao * tsi * cc1sq;
  const double temp = n.d2 * tsi * n.c1 / 3.0;
  n.d3 = (17.0 * ao + sfour) * temp;
  n.d4 = 0.5 * temp * ao * tsi * (221.0 * ao + 31.0 * sfour) * n.c1;
  n.t3cof = n.d2 + 2.0 * cc1sq;
  n.t4cof = 0.25 * (3.0 * n.d3 + n.c1 * (12.0 * n.d2 + 10.0 * cc1sq));
  n.t5cof = 0.2 * (3.0 * n.d4 + 12.0 * n.c1 * n.d3 + 6.0 * n.d2 * n.d2 + 15.0 * cc1sq * (2.0 * n.d2 + cc1sq));
}

}  // namespace

}  // namespace sgp4_detail

std::string_view describe(Sgp4Error error) {
  switch (error) {
    case Sgp4Error::none:
      return "no error";
    case Sgp4Error::mean_eccentricity:
      return "the mean eccentricity is outside [-0.001, 1) (the orbit has decayed under drag)";
    case Sgp4Error::mean_motion:
      return "the mean motion is not above zero";
    case Sgp4Error::perturbed_eccentricity:
      return "the eccentricity with the lunar-solar periodics is outside [0, 1]";
    case Sgp4Error::semi_latus_rectum:
      return "the semi-latus rectum is negative";
    case Sgp4Error::decayed:
      return "the radius is below one Earth radius: the satellite has decayed";
  }
  return "unknown error";
}

Sgp4::Sgp4(const Tle& tle) : tle_(tle), elements_(sgp4_detail::mean_elements(tle)) {
  const sgp4_detail::Gravity& g = sgp4_detail::wgs72();
  sgp4_detail::DragGeometry drag{};
  near_ = sgp4_detail::init_near_earth(elements_, g, drag);
  // Deep space: a period of 225 min or more (Vallado et al. 2006: the one criterion of both SGP4 and SDP4).
  deep_ = sgp4_detail::kTwoPi / near_.mean_motion >= 225.0;
  if (deep_) {
    near_.simplified_drag = true;
    deep_terms_ = sgp4_detail::init_deep_space(elements_, near_, g);
  }
  if (!near_.simplified_drag) sgp4_detail::init_full_drag(near_, drag);
}

}  // namespace hh::scenarios
