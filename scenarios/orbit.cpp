// SPDX-License-Identifier: MIT
#include "scenarios/orbit.hpp"

#include <array>
#include <cmath>
#include <numbers>

#include <GeographicLib/Constants.hpp>
#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/MagneticModel.hpp>
#include <GeographicLib/NormalGravity.hpp>
#include <fmt/format.h>

#include "common/echo.hpp"
#include "common/errors.hpp"
#include "common/time_format.hpp"

namespace hh::scenarios {
namespace {

constexpr double pi = std::numbers::pi;
constexpr double deg = pi / 180.0;
constexpr std::size_t max_points = 10'000'000;

// E − e·sin E = M by Newton's method; converges in a few steps for e < 1 from this start.
double eccentric_anomaly(double mean_anomaly_rad, double e) {
  const double m = std::remainder(mean_anomaly_rad, 2 * pi);
  double E = e < 0.8 ? m + e * std::sin(m) : (m < 0 ? -pi : pi);
  for (int i = 0; i < 50; ++i) {
    const double step = (E - e * std::sin(E) - m) / (1 - e * std::cos(E));
    E -= step;
    if (std::abs(step) < 1e-15) break;
  }
  return E;
}

void require_finite(double value, std::string_view what) {
  if (!std::isfinite(value)) throw InputError(fmt::format("orbit: {} {} is not a finite number", what, value));
}

}  // namespace

double earth_gm_m3_s2() { return GeographicLib::Constants::WGS84_GM(); }
double earth_equatorial_radius_m() { return GeographicLib::Constants::WGS84_a(); }
double earth_j2() {
  static const double j2 = GeographicLib::NormalGravity::WGS84().DynamicalFormFactor(2);
  return j2;
}

OrbitElements OrbitElements::circular(double altitude_m, double inclination_deg, const ModelTime& epoch) {
  OrbitElements e;
  e.semi_major_axis_m = earth_equatorial_radius_m() + altitude_m;
  e.inclination_deg = inclination_deg;
  e.epoch = epoch;
  return e;
}

double OrbitElements::period_s() const {
  return 2 * pi * std::sqrt(semi_major_axis_m * semi_major_axis_m * semi_major_axis_m / earth_gm_m3_s2());
}

void validate(const OrbitElements& o) {
  require_finite(o.semi_major_axis_m, "semi-major axis (m)");
  require_finite(o.eccentricity, "eccentricity");
  require_finite(o.inclination_deg, "inclination (deg)");
  require_finite(o.raan_deg, "RAAN (deg)");
  require_finite(o.arg_perigee_deg, "argument of perigee (deg)");
  require_finite(o.mean_anomaly_deg, "mean anomaly (deg)");
  if (!(o.semi_major_axis_m > 0))
    throw InputError(fmt::format("orbit: semi-major axis {} km must be > 0", o.semi_major_axis_m / 1e3));
  if (!(o.eccentricity >= 0 && o.eccentricity < 1))
    throw InputError(fmt::format("orbit: eccentricity {} must be in [0, 1) (a closed orbit)", o.eccentricity));
  if (!(o.perigee_radius_m() > earth_equatorial_radius_m()))
    throw InputError(
        fmt::format("orbit: perigee {:.3f} km from the Earth's centre (altitude {:.3f} km) is below "
                    "the surface (WGS84 equatorial radius {:.3f} km)",
                    o.perigee_radius_m() / 1e3, (o.perigee_radius_m() - earth_equatorial_radius_m()) / 1e3,
                    earth_equatorial_radius_m() / 1e3));
  if (!(o.inclination_deg >= 0 && o.inclination_deg <= 180))
    throw InputError(fmt::format("orbit: inclination {} deg must be in [0, 180]", o.inclination_deg));
}

std::string_view to_string(AttitudeMode mode) {
  switch (mode) {
    case AttitudeMode::inertial:
      return "inertial";
    case AttitudeMode::nadir:
      return "nadir";
    case AttitudeMode::tumble:
      return "tumble";
    case AttitudeMode::file:
      return "file";
  }
  return "?";
}

AttitudeMode attitude_mode_from_string(std::string_view text) {
  for (AttitudeMode m : {AttitudeMode::inertial, AttitudeMode::nadir, AttitudeMode::tumble, AttitudeMode::file})
    if (text == to_string(m)) return m;
  throw InputError(fmt::format("attitude {} is not one of: inertial, nadir, tumble, file", echo(text)));
}

void validate(const Attitude& a) {
  if (a.mode == AttitudeMode::file && !a.history) throw InputError("attitude: file mode without an attitude file");
  if (a.mode != AttitudeMode::tumble) return;
  const double norm = a.initial_body_to_eci.norm();
  if (!(std::abs(norm - 1.0) <= 1e-3))
    throw InputError(fmt::format("attitude: initial quaternion [{}, {}, {}, {}] has norm {}, not 1",
                                 a.initial_body_to_eci.w(), a.initial_body_to_eci.x(), a.initial_body_to_eci.y(),
                                 a.initial_body_to_eci.z(), norm));
  if (!a.body_rate_deg_s.allFinite())
    throw InputError(fmt::format("attitude: body rate [{}, {}, {}] deg/s is not finite", a.body_rate_deg_s.x(),
                                 a.body_rate_deg_s.y(), a.body_rate_deg_s.z()));
  // Past this, rate × time loses every digit of the angle (1e300 deg/s gave NaN samples): no spacecraft
  // tumbles at 100 turns a second.
  if (!(a.body_rate_deg_s.cwiseAbs().maxCoeff() <= kMaxBodyRate_deg_s))
    throw InputError(
        fmt::format("attitude: body rate [{:g}, {:g}, {:g}] deg/s: each component must be within "
                    "±{:g} deg/s",
                    a.body_rate_deg_s.x(), a.body_rate_deg_s.y(), a.body_rate_deg_s.z(), kMaxBodyRate_deg_s));
}

OrbitState propagate(const OrbitElements& o, double dt) {
  const double a = o.semi_major_axis_m;
  const double e = o.eccentricity;
  const double n = std::sqrt(earth_gm_m3_s2() / (a * a * a));
  const double inc = o.inclination_deg * deg;
  double raan = o.raan_deg * deg;
  double argp = o.arg_perigee_deg * deg;
  if (o.j2_secular) {
    const double p = a * (1 - e * e);
    const double k = n * earth_j2() * std::pow(earth_equatorial_radius_m() / p, 2);
    const double c = std::cos(inc);
    raan += -1.5 * k * c * dt;
    argp += 0.75 * k * (5 * c * c - 1) * dt;
  }
  const double E = eccentric_anomaly(o.mean_anomaly_deg * deg + n * dt, e);
  const double cos_E = std::cos(E), sin_E = std::sin(E);
  const double root = std::sqrt(1 - e * e);
  const double rate = n / (1 - e * cos_E);  // dE/dt
  const Eigen::Vector3d r_pf(a * (cos_E - e), a * root * sin_E, 0);
  const Eigen::Vector3d v_pf(-a * sin_E * rate, a * root * cos_E * rate, 0);
  // Perifocal to ECI: R3(−Ω)·R1(−i)·R3(−ω).
  const Eigen::Matrix3d q =
      (Eigen::AngleAxisd(raan, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(inc, Eigen::Vector3d::UnitX()) *
       Eigen::AngleAxisd(argp, Eigen::Vector3d::UnitZ()))
          .toRotationMatrix();
  return {q * r_pf, q * v_pf};
}

OrbitPropagator::OrbitPropagator(const OrbitElements& elements) : source_(elements) { validate(elements); }
OrbitPropagator::OrbitPropagator(const Tle& tle) : source_(Sgp4(tle)) {}

ModelTime OrbitPropagator::epoch() const {
  if (const auto* e = elements()) return e->epoch;
  return time_from_utc(sgp4()->tle().epoch_utc);
}

OrbitState OrbitPropagator::state(double seconds_since_epoch) const {
  if (const auto* e = elements()) return propagate(*e, seconds_since_epoch);
  const double minutes = seconds_since_epoch / 60.0;
  const Sgp4State s = sgp4()->at(minutes);
  if (s.error != Sgp4Error::none)
    throw InputError(fmt::format("SGP4 error {} at {} min from the TLE epoch: {}", static_cast<int>(s.error), minutes,
                                 describe(s.error)));
  return {s.position_teme_km * 1e3, s.velocity_teme_km_s * 1e3};
}

namespace {
// Points t = 0, step, ... ≤ duration; a duration that is a whole number of steps up to rounding includes its end.
double step_count(const OrbitSampling& s) { return std::floor(s.duration_s / s.step_s * (1 + 1e-12)); }
}  // namespace

std::size_t OrbitSampling::point_count() const { return static_cast<std::size_t>(step_count(*this)) + 1; }

void validate(const OrbitSampling& s) {
  if (!(s.step_s > 0) || !std::isfinite(s.step_s))
    throw InputError(fmt::format("orbit: step {} s must be > 0", s.step_s));
  if (!(s.playback_step_s > 0) || !std::isfinite(s.playback_step_s))
    throw InputError(fmt::format("orbit: playback step {} s must be > 0", s.playback_step_s));
  if (!(s.duration_s >= 0) || !std::isfinite(s.duration_s))
    throw InputError(fmt::format("orbit: duration {} s must be >= 0", s.duration_s));
  if (step_count(s) + 1 > static_cast<double>(max_points))
    throw InputError(fmt::format("orbit: duration {} s at step {} s gives {} points, more than {}", s.duration_s,
                                 s.step_s, step_count(s) + 1, max_points));
}

std::vector<OrbitFieldSample> generate_orbit_field(const OrbitElements& elements, const Attitude& attitude,
                                                   const MagneticFieldModel& model, const ModelTime& start,
                                                   double duration_s, double step_s, Extrapolation extrapolation) {
  return generate_orbit_field(OrbitPropagator(elements), attitude, model, start, duration_s, step_s, extrapolation);
}

std::vector<OrbitFieldSample> generate_orbit_field(const OrbitPropagator& orbit, const Attitude& attitude,
                                                   const MagneticFieldModel& model, const ModelTime& start,
                                                   double duration_s, double step_s, Extrapolation extrapolation,
                                                   const PolarMotion& polar_motion) {
  validate(attitude);
  validate(polar_motion);
  const OrbitSampling sampling{duration_s, step_s, step_s};
  validate(sampling);
  const std::size_t count = sampling.point_count();
  if (attitude.mode == AttitudeMode::file) attitude.history->check_covers(start.utc, duration_s, step_s);

  const GeographicLib::Geocentric& earth = GeographicLib::Geocentric::WGS84();
  const GeographicLib::MagneticModel& field = model.geographiclib_model();
  // Whole nanoseconds first, then seconds: the offset from the epoch carries no rounding of its own.
  const double start_after_epoch_s = std::chrono::duration<double>(start.utc - orbit.epoch().utc).count();
  const Eigen::Quaterniond q0 = attitude.initial_body_to_eci.normalized();
  const Eigen::Vector3d rate_rad_s = attitude.body_rate_deg_s * deg;
  std::vector<double> enu_to_ecef_row_major(9);

  std::vector<OrbitFieldSample> out(count);
  for (std::size_t i = 0; i < count; ++i) {
    OrbitFieldSample& s = out[i];
    s.t_s = static_cast<double>(i) * step_s;
    const ModelTime now = time_after(start, s.t_s);
    s.utc = now.utc;
    s.decimal_year = now.decimal_year;
    OrbitState state;
    try {
      state = orbit.state(start_after_epoch_s + s.t_s);
    } catch (const InputError& e) {
      throw InputError(fmt::format("orbit at t = {} s ({}): {}", s.t_s, utc_iso8601(s.utc), e.what()));
    }
    s.position_eci_m = state.position_eci_m;
    s.velocity_eci_m_s = state.velocity_eci_m_s;

    const Eigen::Matrix3d eci_to_ecef = ecef_from_teme(now.utc, polar_motion);
    const Eigen::Vector3d r_ecef = eci_to_ecef * state.position_eci_m;
    earth.Reverse(r_ecef.x(), r_ecef.y(), r_ecef.z(), s.lat_deg, s.lon_deg, s.height_m, enu_to_ecef_row_major);
    model.check_query(s.lat_deg, s.lon_deg, s.height_m, s.decimal_year, extrapolation);

    double east_nT = 0, north_nT = 0, up_nT = 0;
    field(s.decimal_year, s.lat_deg, s.lon_deg, s.height_m, east_nT, north_nT, up_nT);
    s.field_ned_uT = Eigen::Vector3d(north_nT, east_nT, -up_nT) * 1e-3;
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> enu_to_ecef(enu_to_ecef_row_major.data());
    const Eigen::Vector3d b_eci_uT =
        eci_to_ecef.transpose() * (enu_to_ecef * Eigen::Vector3d(east_nT, north_nT, up_nT)) * 1e-3;

    switch (attitude.mode) {
      case AttitudeMode::inertial:
        s.field_body_uT = b_eci_uT;
        break;
      case AttitudeMode::nadir: {
        const Eigen::Vector3d z = -state.position_eci_m.normalized();
        const Eigen::Vector3d y = -state.position_eci_m.cross(state.velocity_eci_m_s).normalized();
        const Eigen::Vector3d x = y.cross(z);
        s.field_body_uT = Eigen::Vector3d(x.dot(b_eci_uT), y.dot(b_eci_uT), z.dot(b_eci_uT));
        break;
      }
      case AttitudeMode::tumble: {
        const double angle = rate_rad_s.norm() * s.t_s;
        const Eigen::Quaterniond q =
            angle > 0 ? q0 * Eigen::Quaterniond(Eigen::AngleAxisd(angle, rate_rad_s.normalized())) : q0;
        s.field_body_uT = q.conjugate() * b_eci_uT;
        break;
      }
      case AttitudeMode::file:
        s.field_body_uT = attitude.history->at(s.t_s, start.utc).conjugate() * b_eci_uT;
        break;
    }
  }
  return out;
}

}  // namespace hh::scenarios
