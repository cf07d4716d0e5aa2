// SPDX-License-Identifier: MIT
#include "scenarios/orbit.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <catch2/catch.hpp>

#include "common/errors.hpp"

using namespace hh::scenarios;
using Catch::Matchers::Contains;

namespace {
constexpr double deg = std::numbers::pi / 180;

const MagneticFieldModel& wmm() {
  static const MagneticFieldModel model = MagneticFieldModel::open();
  return model;
}

OrbitElements leo(double altitude_km, double inclination_deg) {
  return OrbitElements::circular(altitude_km * 1e3, inclination_deg, parse_time("2025-08-01T00:00:00Z"));
}

double geocentric_lat_deg(const Eigen::Vector3d& r) { return std::asin(r.z() / r.norm()) / deg; }

// RAAN from the orbit normal h = r × v: the node lies along z × h.
double raan_deg(const OrbitState& s) {
  const Eigen::Vector3d h = s.position_eci_m.cross(s.velocity_eci_m_s);
  return std::atan2(h.x(), -h.y()) / deg;
}
// Argument of perigee from the state: angle from the node to the eccentricity vector, in the orbit plane.
double arg_perigee_deg(const OrbitState& s) {
  const Eigen::Vector3d& r = s.position_eci_m;
  const Eigen::Vector3d& v = s.velocity_eci_m_s;
  const Eigen::Vector3d h = r.cross(v);
  const Eigen::Vector3d e = v.cross(h) / 3.986004418e14 - r.normalized();
  const Eigen::Vector3d node = Eigen::Vector3d::UnitZ().cross(h).normalized();
  const double angle = std::acos(std::clamp(node.dot(e.normalized()), -1.0, 1.0)) / deg;
  return e.z() >= 0 ? angle : 360 - angle;
}
}  // namespace

TEST_CASE("the orbit closes after the Kepler period 2*pi*sqrt(a^3/mu)", "[orbit][kepler]") {
  for (double e : {0.0, 0.3, 0.7}) {
    OrbitElements o;
    o.semi_major_axis_m = 12'000e3;
    o.eccentricity = e;
    o.inclination_deg = 63.4;
    o.raan_deg = 40;
    o.arg_perigee_deg = 270;
    o.mean_anomaly_deg = 0;  // at perigee
    INFO("e = " << e);
    const double period = 2 * std::numbers::pi * std::sqrt(std::pow(12'000e3, 3) / 3.986004418e14);
    CHECK(o.period_s() == Approx(period).epsilon(1e-15));
    const OrbitState s0 = propagate(o, 0), s1 = propagate(o, period);
    CHECK((s1.position_eci_m - s0.position_eci_m).norm() < 1e-4);
    CHECK((s1.velocity_eci_m_s - s0.velocity_eci_m_s).norm() < 1e-7);
    // Half a period after perigee the satellite is at apogee a(1+e); a tenth of a period short of closing, it
    // is far from the start (so the closure above is not trivially true).
    CHECK(propagate(o, period / 2).position_eci_m.norm() == Approx(12'000e3 * (1 + e)).epsilon(1e-12));
    CHECK(s0.position_eci_m.norm() == Approx(12'000e3 * (1 - e)).epsilon(1e-12));
    CHECK((propagate(o, 0.9 * period).position_eci_m - s0.position_eci_m).norm() > 1000e3);
    // Energy: vis-viva v² = μ(2/r − 1/a) at an arbitrary time.
    const OrbitState s = propagate(o, 1234.5);
    CHECK(s.velocity_eci_m_s.squaredNorm() ==
          Approx(3.986004418e14 * (2 / s.position_eci_m.norm() - 1 / 12'000e3)).epsilon(1e-12));
  }
}

TEST_CASE("a polar orbit's ground track reaches |lat| = inclination", "[orbit][groundtrack]") {
  for (double inclination : {90.0, 97.4, 51.6}) {
    INFO("inclination " << inclination);
    const auto samples = generate_orbit_field(leo(500, inclination), Attitude::inertial(), wmm(),
                                              parse_time("2025-08-01T00:00:00Z"), 5700, 1);
    double max_geocentric = 0, max_geodetic = 0;
    for (const auto& s : samples) {
      max_geocentric = std::max(max_geocentric, std::abs(geocentric_lat_deg(s.position_eci_m)));
      max_geodetic = std::max(max_geodetic, std::abs(s.lat_deg));
    }
    // The orbit plane tilts by i (retrograde: 180 − i) from the equator. At 1 s steps the satellite moves
    // 0.063° along the orbit: the sampled maximum is within (0.063°)²/2 of a rounded peak, but within half a
    // step of the sharp one over the pole of a 90° orbit.
    const double expected = std::min(inclination, 180 - inclination);
    const double step_deg = 360 / leo(500, inclination).period_s();
    CHECK(max_geocentric == Approx(expected).epsilon(0).margin(inclination == 90 ? step_deg / 2 : 1e-4));
    // Geodetic latitude exceeds geocentric by at most f·sin(2φ)·(a/r) ≈ 0.19° (here 500 km up).
    CHECK(max_geodetic > max_geocentric);
    CHECK(max_geodetic < max_geocentric + 0.19);
  }
}

TEST_CASE("in inertial mode the body-frame magnitude equals the NED magnitude at every step", "[orbit][frames]") {
  OrbitElements o = leo(600, 97.8);
  o.eccentricity = 0.01;
  o.raan_deg = 123;
  o.arg_perigee_deg = 45;
  o.j2_secular = true;
  for (const Attitude& a : {Attitude::inertial(), Attitude::nadir(),
                            Attitude::tumble(Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5), Eigen::Vector3d(2, -7, 11))}) {
    INFO("attitude " << to_string(a.mode));
    const auto samples = generate_orbit_field(o, a, wmm(), o.epoch, 5800, 10);
    REQUIRE(samples.size() == 581);
    for (const auto& s : samples) CHECK(s.field_body_uT.norm() == Approx(s.field_ned_uT.norm()).epsilon(1e-12));
  }
}

TEST_CASE("|B| along 500 km orbits over a day stays within the model's physical range", "[orbit][range]") {
  // At 500-520 km, WMM2025 ranges from ~18.3 µT (South Atlantic Anomaly) to ~51.8 µT (south of Australia,
  // near the south magnetic pole): both checked against the independent JavaScript WMM (geomagnetism@0.2.0)
  // at the extreme points, 18.3035 and 51.8174 µT.
  double b_min = 1e9, b_max = 0;
  for (double inclination : {0.0, 51.6, 97.4}) {
    const auto samples = generate_orbit_field(leo(500, inclination), Attitude::nadir(), wmm(),
                                              parse_time("2025-08-01T00:00:00Z"), 86400, 10);
    for (const auto& s : samples) {
      b_min = std::min(b_min, s.field_body_uT.norm());
      b_max = std::max(b_max, s.field_body_uT.norm());
      CHECK(s.height_m > 500e3 - 1);  // a circular orbit above the equatorial radius: higher elsewhere
      CHECK(s.height_m < 522e3);      // at most the flattening, a·f = 21.4 km, higher over the poles
    }
  }
  CHECK(b_min > 18.0);
  CHECK(b_max < 52.0);
  // The day's orbits do visit both extremes.
  CHECK(b_min < 18.5);
  CHECK(b_max > 51.5);
}

TEST_CASE("nadir frame: z is down, x along the velocity", "[orbit][frames]") {
  // A polar circular orbit starts at the ascending node on the equator: velocity due north, so the LVLH axes
  // are exactly north, east, down there (geodetic = geocentric on the equator).
  const OrbitElements polar = leo(500, 90);
  const auto samples = generate_orbit_field(polar, Attitude::nadir(), wmm(), polar.epoch, 600, 60);
  const auto& s0 = samples.front();
  CHECK(s0.lat_deg == Approx(0).epsilon(0).margin(1e-9));
  CHECK((s0.field_body_uT - s0.field_ned_uT).norm() < 1e-9);
  // Elsewhere z stays on the geocentric nadir: within 0.2° of the geodetic down.
  for (const auto& s : samples) {
    const double angle = std::acos(std::clamp(s.field_body_uT.z() / s.field_body_uT.norm(), -1.0, 1.0)) -
                         std::acos(std::clamp(s.field_ned_uT.z() / s.field_ned_uT.norm(), -1.0, 1.0));
    CHECK(std::abs(angle) < 0.2 * deg);
  }
}

TEST_CASE("tumble: a constant body rate rotates the inertial field backwards", "[orbit][frames]") {
  const OrbitElements o = leo(500, 45);
  const auto inertial = generate_orbit_field(o, Attitude::inertial(), wmm(), o.epoch, 4, 1);
  // 90°/s about body z from identity: after 1 s, body x is ECI y, so b_body = (b_y, −b_x, b_z).
  const auto spun = generate_orbit_field(
      o, Attitude::tumble(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 90)), wmm(), o.epoch, 4, 1);
  const Eigen::Vector3d b = inertial[1].field_body_uT;
  CHECK((spun[1].field_body_uT - Eigen::Vector3d(b.y(), -b.x(), b.z())).norm() < 1e-12);
  CHECK((spun[4].field_body_uT - inertial[4].field_body_uT).norm() < 1e-12);  // a full turn
  // Zero rate: the fixed attitude q0 throughout.
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(30 * deg, Eigen::Vector3d(1, 1, 0).normalized()));
  const auto fixed = generate_orbit_field(o, Attitude::tumble(q0, Eigen::Vector3d::Zero()), wmm(), o.epoch, 4, 1);
  CHECK((fixed[3].field_body_uT - q0.conjugate() * inertial[3].field_body_uT).norm() < 1e-12);
}

// Figures from an independent calculation (JavaScript under node 20, written for this check by other means:
// Kepler's equation by bisection, closed-form ECI position and velocity, IAU 1982 GMST in its seconds form,
// geodetic latitude by fixed-point iteration, explicit NED basis vectors, Rodrigues rotation matrices; the
// field from the npm package geomagnetism@0.2.0's own WMM code). Orbit: a = R + 500 km, e = 0.01,
// i = 97.4°, RAAN 30°, ω 40°, M0 10° at 2026-03-01T00:00:00Z with J2 drift; the point 1234 s later.
TEST_CASE("one orbit point agrees with an independent calculation", "[orbit][independent]") {
  OrbitElements o = leo(500, 97.4);
  o.epoch = parse_time("2026-03-01T00:00:00Z");
  o.eccentricity = 0.01;
  o.raan_deg = 30;
  o.arg_perigee_deg = 40;
  o.mean_anomaly_deg = 10;
  o.j2_secular = true;
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(90 * deg, Eigen::Vector3d::UnitX()));
  const Eigen::Vector3d rate(1, 2, -3);

  const auto nadir = generate_orbit_field(o, Attitude::nadir(), wmm(), o.epoch, 1234, 1234);
  const auto inertial = generate_orbit_field(o, Attitude::inertial(), wmm(), o.epoch, 1234, 1234);
  const auto tumble = generate_orbit_field(o, Attitude::tumble(q0, rate), wmm(), o.epoch, 1234, 1234);
  REQUIRE(nadir.size() == 2);
  const auto& s = nadir[1];
  CHECK(hh::scenarios::utc_text(time_from_utc(s.utc)) == "2026-03-01T00:20:34.000Z");
  // The two forms of the IAU 1982 GMST, and the other's Julian-date arithmetic (ulp of 2.46e6 days = 40 µs),
  // differ by ~1e-7°: 0.01 m along the track, so angles and positions are compared to 1e-6° and 1 mm.
  CHECK(gmst_rad(s.utc) / deg == Approx(163.96979749898117).epsilon(0).margin(1e-6));
  CHECK((s.position_eci_m - Eigen::Vector3d(-3432815.6877555638, -2774038.604398497, 5273506.101501035)).norm() <
        1e-3);
  CHECK((s.velocity_eci_m_s - Eigen::Vector3d(-5447.24238187509, -2437.470811803271, -4728.831463422131)).norm() <
        1e-6);
  CHECK(s.lat_deg == Approx(50.24824199757898).epsilon(0).margin(1e-6));
  CHECK(s.lon_deg == Approx(54.971680551944765).epsilon(0).margin(1e-6));
  CHECK(s.height_m == Approx(511189.8171387091).epsilon(0).margin(1e-3));
  CHECK((s.field_ned_uT - Eigen::Vector3d(15.65447416674071, 2.424005722759803, 39.91801844453171)).norm() < 1e-6);
  CHECK((s.field_body_uT - Eigen::Vector3d(-15.702784184523821, 0.7422531615728825, 39.965712689973415)).norm() <
        1e-6);
  CHECK((inertial[1].field_body_uT - Eigen::Vector3d(30.738515870087248, 21.723081354302444, -20.679408606095336))
            .norm() < 1e-6);
  CHECK(
      (tumble[1].field_body_uT - Eigen::Vector3d(-8.905131236342134, -21.97987872256381, -35.80461046742457)).norm() <
      1e-6);
}

TEST_CASE("J2: a 500 km orbit at 97.4 deg is sun-synchronous, 63.43 deg freezes the perigee", "[orbit][j2]") {
  // Published fact: sun-synchronous at 500 km needs i ≈ 97.4°, i.e. RAAN advances 360°/365.2422 d = 0.9856°/d.
  OrbitElements sso = leo(500, 97.4);
  sso.j2_secular = true;
  const double day = 86400;
  CHECK(raan_deg(propagate(sso, day)) - raan_deg(propagate(sso, 0)) == Approx(0.9856).epsilon(0).margin(0.01));
  sso.j2_secular = false;
  CHECK(raan_deg(propagate(sso, day)) - raan_deg(propagate(sso, 0)) == Approx(0).epsilon(0).margin(1e-9));

  // At the critical inclination asin(2/√5) = 63.435° the perigee does not drift; at 50° it does (Molniya).
  auto perigee_drift_deg = [&](double inclination) {
    OrbitElements o;
    o.semi_major_axis_m = 26'600e3;
    o.eccentricity = 0.7;
    o.inclination_deg = inclination;
    o.arg_perigee_deg = 270;
    o.j2_secular = true;
    return arg_perigee_deg(propagate(o, 30 * day)) - arg_perigee_deg(propagate(o, 0));
  };
  CHECK(perigee_drift_deg(std::asin(2 / std::sqrt(5.0)) / deg) == Approx(0).epsilon(0).margin(1e-6));
  // 0.75·n·J2·(R/p)²·(5cos²i − 1) over 30 days = 4.1346°.
  CHECK(perigee_drift_deg(50) == Approx(4.1346).epsilon(0).margin(1e-3));
}

TEST_CASE("a run starting after the epoch continues the same orbit", "[orbit]") {
  const OrbitElements o = leo(700, 98.2);
  const auto from_epoch = generate_orbit_field(o, Attitude::nadir(), wmm(), o.epoch, 1200, 10);
  const auto later = generate_orbit_field(o, Attitude::nadir(), wmm(), time_after(o.epoch, 600), 600, 10);
  REQUIRE(later.size() == 61);
  CHECK(later.front().t_s == 0);
  CHECK(later.front().utc == from_epoch[60].utc);
  CHECK((later.back().position_eci_m - from_epoch.back().position_eci_m).norm() < 1e-6);
  CHECK((later.back().field_body_uT - from_epoch.back().field_body_uT).norm() < 1e-12);
}

TEST_CASE("sampling: points at 0, step, ... up to the duration, playback compresses time", "[orbit][sampling]") {
  CHECK(OrbitSampling{5700, 1, 1}.point_count() == 5701);
  CHECK(OrbitSampling{5700, 10, 1}.point_count() == 571);
  CHECK(OrbitSampling{5705, 10, 1}.point_count() == 571);
  CHECK(OrbitSampling{0.3, 0.1, 1}.point_count() == 4);  // 0.3/0.1 is 2.9999999999999996 in binary
  CHECK(OrbitSampling{0, 10, 1}.point_count() == 1);
  const OrbitSampling s{5700, 10, 0.5};
  CHECK(s.time_compression() == 20);
  CHECK(s.playback_duration_s() == 285.5);
}

TEST_CASE("bad elements, attitudes and sampling are input errors naming the value", "[orbit][errors]") {
  const ModelTime t = parse_time("2025-08-01");
  auto elements = [&](double a_km, double e, double i) {
    OrbitElements o;
    o.semi_major_axis_m = a_km * 1e3;
    o.eccentricity = e;
    o.inclination_deg = i;
    o.epoch = t;
    return o;
  };
  CHECK_THROWS_WITH(validate(elements(7000, -0.1, 50)), Contains("eccentricity -0.1"));
  CHECK_THROWS_WITH(validate(elements(7000, 1.0, 50)), Contains("eccentricity 1 must be in [0, 1)"));
  CHECK_THROWS_WITH(validate(elements(7000, 0.1, 50)),
                    Contains("perigee 6300.000 km") && Contains("below the surface"));
  CHECK_THROWS_WITH(validate(elements(6378.137, 0, 50)), Contains("below the surface"));
  CHECK_NOTHROW(validate(elements(6378.2, 0, 50)));
  CHECK_THROWS_WITH(validate(elements(-7000, 0, 50)), Contains("semi-major axis -7000"));
  CHECK_THROWS_WITH(validate(elements(7000, 0, 180.5)), Contains("inclination 180.5"));
  CHECK_THROWS_WITH(validate(elements(7000, 0, NAN)), Contains("inclination (deg) nan"));
  CHECK_THROWS_WITH(validate(Attitude::tumble(Eigen::Quaterniond(2, 0, 0, 0), Eigen::Vector3d::Zero())),
                    Contains("norm 2"));
  CHECK_THROWS_WITH(validate(Attitude::tumble(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, NAN, 0))),
                    Contains("not finite"));
  CHECK_THROWS_WITH(attitude_mode_from_string("spin"), Contains("'spin'") && Contains("inertial, nadir, tumble"));

  const OrbitElements o = leo(500, 97.4);
  CHECK_THROWS_WITH(generate_orbit_field(o, Attitude::nadir(), wmm(), t, 100, 0), Contains("step 0 s must be > 0"));
  CHECK_THROWS_WITH(generate_orbit_field(o, Attitude::nadir(), wmm(), t, 100, -1), Contains("step -1 s"));
  CHECK_THROWS_WITH(generate_orbit_field(o, Attitude::nadir(), wmm(), t, -5, 1), Contains("duration -5 s"));
  CHECK_THROWS_WITH(generate_orbit_field(o, Attitude::nadir(), wmm(), t, 1e9, 1e-3), Contains("more than 10000000"));
  CHECK_THROWS_WITH(validate(OrbitSampling{100, 10, 0}), Contains("playback step 0 s"));
  // The model's validity: a 900 km orbit is above WMM2025's 850 km, and 2031 is after its end ...
  CHECK_THROWS_WITH(generate_orbit_field(leo(900, 97.4), Attitude::nadir(), wmm(), t, 10, 10),
                    Contains("outside the range of model wmm2025"));
  CHECK_THROWS_WITH(generate_orbit_field(o, Attitude::nadir(), wmm(), parse_time("2031-01-01"), 10, 10),
                    Contains("outside the validity of model wmm2025"));
  // ... unless extrapolation is allowed.
  CHECK(generate_orbit_field(leo(900, 97.4), Attitude::nadir(), wmm(), parse_time("2031-01-01"), 10, 10,
                             Extrapolation::allow)
            .size() == 2);
}
