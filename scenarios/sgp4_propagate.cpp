// SPDX-License-Identifier: MIT
// SGP4's propagation to a time: secular gravity and drag, the deep-space secular and periodic terms, the
// long-period J3 terms, Kepler's equation in Lyddane's (e cos ω, e sin ω) form, the short-period J2 terms and the
// position and velocity (Hoots & Roehrich 1980, SGP4 §6 and the DEEP subroutine; Vallado et al. 2006, their
// function sgp4, "improved" mode).
#include <cmath>

#include "scenarios/sgp4.hpp"

namespace hh::scenarios {
namespace {

using sgp4_detail::kTwoPi;

// Kepler's equation for the eccentric longitude E + ω: u = E + ω − (axn sin(E+ω) − ayn cos(E+ω)), by Newton's
// method with the step limited to 0.95 rad, at most 10 iterations (STR#3 §6).
struct Kepler {
  double sin_eo1, cos_eo1;
};
Kepler solve_kepler(double u, double axnl, double aynl) {
  double eo1 = u, tem5 = 9999.9, sineo1 = 0, coseo1 = 0;
  for (int k = 1; std::fabs(tem5) >= 1.0e-12 && k <= 10; ++k) {
    sineo1 = std::sin(eo1);
    coseo1 = std::cos(eo1);
    tem5 = 1.0 - coseo1 * axnl - sineo1 * aynl;
    tem5 = (u - aynl * coseo1 + axnl * sineo1 - eo1) / tem5;
    if (std::fabs(tem5) >= 0.95) tem5 = tem5 > 0.0 ? 0.95 : -0.95;
    eo1 = eo1 + tem5;
  }
  return {sineo1, coseo1};
}

Sgp4State failed(Sgp4Error error) {
  Sgp4State s;
  s.error = error;
  return s;
}

}  // namespace

Sgp4State Sgp4::at(double t) const {
  const sgp4_detail::Gravity& g = sgp4_detail::wgs72();
  const sgp4_detail::NearEarthTerms& n = near_;
  const sgp4_detail::MeanElements& m = elements_;
  const double x2o3 = 2.0 / 3.0;

  // Secular gravity (J2, J4) and drag.
  const double xmdf = m.mean_anomaly + n.mdot * t;
  const double argpdf = m.arg_perigee + n.argpdot * t;
  const double nodedf = m.raan + n.nodedot * t;
  const double t2 = t * t;
  sgp4_detail::Elements e{m.eccentricity, m.inclination, nodedf + n.nodecf * t2, argpdf, xmdf};
  double tempa = 1.0 - n.c1 * t;
  double tempe = m.bstar * n.c4 * t;
  double templ = n.t2cof * t2;
  if (!n.simplified_drag) {
    const double delomg = n.omgcof * t;
    const double delmtemp = 1.0 + n.eta * std::cos(xmdf);
    const double delm = n.xmcof * (delmtemp * delmtemp * delmtemp - n.delmo);
    const double temp = delomg + delm;
    e.mean_anomaly = xmdf + temp;
    e.arg_perigee = argpdf - temp;
    const double t3 = t2 * t, t4 = t3 * t;
    tempa = tempa - n.d2 * t2 - n.d3 * t3 - n.d4 * t4;
    tempe = tempe + m.bstar * n.c5 * (std::sin(e.mean_anomaly) - n.sinmao);
    templ = templ + n.t3cof * t3 + t4 * (n.t4cof + t * n.t5cof);
  }
  double nm = n.mean_motion;
  if (deep_) nm = sgp4_detail::apply_deep_space_secular(deep_terms_, m, n, t, e);
  if (nm <= 0.0) return failed(Sgp4Error::mean_motion);

  const double am = std::pow(g.xke_per_min / nm, x2o3) * tempa * tempa;
  nm = g.xke_per_min / std::pow(am, 1.5);
  e.eccentricity = e.eccentricity - tempe;
  if (e.eccentricity >= 1.0 || e.eccentricity < -0.001) return failed(Sgp4Error::mean_eccentricity);
  if (e.eccentricity < 1.0e-6) e.eccentricity = 1.0e-6;
  e.mean_anomaly = e.mean_anomaly + n.mean_motion * templ;
  const double xlm = sgp4_detail::wrap_two_pi(e.mean_anomaly + e.arg_perigee + e.raan);
  e.raan = std::fmod(e.raan, kTwoPi);  // the sign kept, as the reference keeps it
  e.arg_perigee = sgp4_detail::wrap_two_pi(e.arg_perigee);
  e.mean_anomaly = sgp4_detail::wrap_two_pi(xlm - e.arg_perigee - e.raan);

  // Deep space: the lunar-solar periodics, then an inclination that went negative flipped over the node.
  double aycof = n.aycof, xlcof = n.xlcof, con41 = n.con41, x1mth2 = n.x1mth2, x7thm1 = n.x7thm1;
  if (deep_) {
    sgp4_detail::add_lunar_solar_periodics(deep_terms_, t, e);
    if (e.inclination < 0.0) {
      e.inclination = -e.inclination;
      e.raan = e.raan + std::numbers::pi;
      e.arg_perigee = e.arg_perigee - std::numbers::pi;
    }
    if (e.eccentricity < 0.0 || e.eccentricity > 1.0) return failed(Sgp4Error::perturbed_eccentricity);
  }
  const double sinip = std::sin(e.inclination), cosip = std::cos(e.inclination);
  if (deep_) {
    aycof = -0.5 * g.j3_over_j2 * sinip;
    const double one_plus_cos = std::fabs(cosip + 1.0) > 1.5e-12 ? 1.0 + cosip : 1.5e-12;
    xlcof = -0.25 * g.j3_over_j2 * sinip * (3.0 + 5.0 * cosip) / one_plus_cos;
  }

  // Long-period periodics (J3), in Lyddane's variables axn = e cos ω, ayn = e sin ω + ...
  const double ep = e.eccentricity;
  const double axnl = ep * std::cos(e.arg_perigee);
  double temp = 1.0 / (am * (1.0 - ep * ep));
  const double aynl = ep * std::sin(e.arg_perigee) + temp * aycof;
  const double xl = e.mean_anomaly + e.arg_perigee + e.raan + temp * xlcof * axnl;

  const double u = sgp4_detail::wrap_two_pi(xl - e.raan);
  const Kepler k = solve_kepler(u, axnl, aynl);
  const double ecose = axnl * k.cos_eo1 + aynl * k.sin_eo1;
  const double esine = axnl * k.sin_eo1 - aynl * k.cos_eo1;
  const double el2 = axnl * axnl + aynl * aynl;
  const double pl = am * (1.0 - el2);
  if (pl < 0.0) return failed(Sgp4Error::semi_latus_rectum);

  // Short-period periodics (J2) and the orientation of the orbit.
  const double rl = am * (1.0 - ecose);
  const double rdotl = std::sqrt(am) * esine / rl;
  const double rvdotl = std::sqrt(pl) / rl;
  const double betal = std::sqrt(1.0 - el2);
  temp = esine / (1.0 + betal);
  const double sinu = am / rl * (k.sin_eo1 - aynl - axnl * temp);
  const double cosu = am / rl * (k.cos_eo1 - axnl + aynl * temp);
  double su = std::atan2(sinu, cosu);
  const double sin2u = (cosu + cosu) * sinu;
  const double cos2u = 1.0 - 2.0 * sinu * sinu;
  temp = 1.0 / pl;
  const double temp1 = 0.5 * g.j2 * temp;
  const double temp2 = temp1 * temp;
  if (deep_) {
    const double cosisq = cosip * cosip;
    con41 = 3.0 * cosisq - 1.0;
    x1mth2 = 1.0 - cosisq;
    x7thm1 = 7.0 * cosisq - 1.0;
  }
  const double mrt = rl * (1.0 - 1.5 * temp2 * betal * con41) + 0.5 * temp1 * x1mth2 * cos2u;
  su = su - 0.25 * temp2 * x7thm1 * sin2u;
  const double xnode = e.raan + 1.5 * temp2 * cosip * sin2u;
  const double xinc = e.inclination + 1.5 * temp2 * cosip * sinip * cos2u;
  const double mvt = rdotl - nm * temp1 * x1mth2 * sin2u / g.xke_per_min;
  const double rvdot = rvdotl + nm * temp1 * (x1mth2 * cos2u + 1.5 * con41) / g.xke_per_min;

  // Unit vectors: U towards the satellite, V along the orbit (STR#3 §6, the last equations).
  const double sinsu = std::sin(su), cossu = std::cos(su);
  const double snod = std::sin(xnode), cnod = std::cos(xnode);
  const double sini = std::sin(xinc), cosi = std::cos(xinc);
  const double xmx = -snod * cosi, xmy = cnod * cosi;
  const Eigen::Vector3d uv(xmx * sinsu + cnod * cossu, xmy * sinsu + snod * cossu, sini * sinsu);
  const Eigen::Vector3d vv(xmx * cossu - cnod * sinsu, xmy * cossu - snod * sinsu, sini * cossu);
  const double km_per_s = g.radius_km * g.xke_per_min / 60.0;
  const double mr = mrt * g.radius_km;

  Sgp4State s;
  s.position_teme_km = Eigen::Vector3d(mr * uv.x(), mr * uv.y(), mr * uv.z());
  s.velocity_teme_km_s =
      Eigen::Vector3d((mvt * uv.x() + rvdot * vv.x()) * km_per_s, (mvt * uv.y() + rvdot * vv.y()) * km_per_s,
                      (mvt * uv.z() + rvdot * vv.z()) * km_per_s);
  if (mrt < 1.0) s.error = Sgp4Error::decayed;
  return s;
}

}  // namespace hh::scenarios
