// SPDX-License-Identifier: MIT
#pragma once
// The geomagnetic field seen by a satellite along its orbit, in its body frame: what the cage must reproduce.
//
// Two propagators:
// - Kepler: two-body motion with, optionally, the secular J2 drift of the right ascension of the ascending
//   node and of the argument of perigee (the mean anomaly advances at the Keplerian mean motion). Its ECI is the
//   frame of the equator and equinox of date (z on the Earth's rotation axis).
// - SGP4 (scenarios/sgp4.hpp) from a TLE, in TEME, the frame its element sets are made in.
// Either frame goes to ECEF by the Greenwich mean sidereal time (IAU 1982, UT1 = UTC) and, when given, polar
// motion (scenarios/earth_rotation.hpp); for the Kepler orbit precession and nutation are neglected
// (arc-minutes, far below what a cage resolves). Geodetic latitude, longitude and height come from
// GeographicLib's WGS84 Geocentric, the field from a MagneticFieldModel.
#include <chrono>
#include <memory>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "scenarios/attitude_file.hpp"
#include "scenarios/earth_rotation.hpp"
#include "scenarios/magnetic_field_model.hpp"
#include "scenarios/model_time.hpp"
#include "scenarios/sgp4.hpp"
#include "scenarios/tle.hpp"

namespace hh::scenarios {

// The largest body rate of a tumbling attitude, per axis (36000 deg/s: 100 turns a second).
inline constexpr double kMaxBodyRate_deg_s = 36000;

// WGS84 figures used by the propagator (GeographicLib::Constants and NormalGravity::WGS84()).
[[nodiscard]] double earth_gm_m3_s2();             // 3.986004418e14
[[nodiscard]] double earth_equatorial_radius_m();  // 6378137
[[nodiscard]] double earth_j2();                   // 1.0826298e-3, WGS84 normal gravity's dynamical form factor

struct OrbitElements {
  double semi_major_axis_m = 0;
  double eccentricity = 0;
  double inclination_deg = 0;
  double raan_deg = 0;          // right ascension of the ascending node, at the epoch
  double arg_perigee_deg = 0;   // at the epoch
  double mean_anomaly_deg = 0;  // at the epoch
  ModelTime epoch{};
  bool j2_secular = false;  // drift RAAN and argument of perigee by J2

  // A circular orbit `altitude_m` above the WGS84 equatorial radius.
  [[nodiscard]] static OrbitElements circular(double altitude_m, double inclination_deg, const ModelTime& epoch);

  // Semi-major axis minus the WGS84 equatorial radius.
  [[nodiscard]] double altitude_m() const { return semi_major_axis_m - earth_equatorial_radius_m(); }
  [[nodiscard]] double perigee_radius_m() const { return semi_major_axis_m * (1 - eccentricity); }
  [[nodiscard]] double apogee_radius_m() const { return semi_major_axis_m * (1 + eccentricity); }
  // Keplerian period 2π·sqrt(a³/μ).
  [[nodiscard]] double period_s() const;
};

// Throws hh::InputError naming the element: a ≤ 0, e < 0 or e ≥ 1, perigee radius at or below the WGS84
// equatorial radius, inclination outside [0, 180] deg, or a value that is not finite.
void validate(const OrbitElements& elements);

// The body frame. "ECI" below is the orbit's inertial frame: the equator and equinox of date of a Kepler orbit,
// TEME of a TLE.
enum class AttitudeMode {
  inertial,  // body axes = ECI axes
  nadir,     // LVLH: +z to nadir (-r), +y along the negative orbit normal (-r×v), +x = y×z (along velocity)
  tumble,    // constant body rate from an initial attitude
  file,      // a body-to-ECI quaternion history read from a file, slerp between its rows (attitude_file.hpp)
};
[[nodiscard]] std::string_view to_string(AttitudeMode mode);
// "inertial", "nadir", "tumble" or "file"; throws hh::InputError listing them otherwise.
[[nodiscard]] AttitudeMode attitude_mode_from_string(std::string_view text);

struct Attitude {
  AttitudeMode mode = AttitudeMode::nadir;
  // tumble only: the attitude at the start of the run, as the rotation taking body vectors into ECI
  // (v_eci = q·v_body), and the constant angular rate in body axes.
  Eigen::Quaterniond initial_body_to_eci = Eigen::Quaterniond::Identity();
  Eigen::Vector3d body_rate_deg_s = Eigen::Vector3d::Zero();
  // file only: the history (same convention as initial_body_to_eci).
  std::shared_ptr<const AttitudeHistory> history;

  [[nodiscard]] static Attitude inertial() { return {AttitudeMode::inertial, {}, {}, {}}; }
  [[nodiscard]] static Attitude nadir() { return {AttitudeMode::nadir, {}, {}, {}}; }
  [[nodiscard]] static Attitude tumble(const Eigen::Quaterniond& initial_body_to_eci,
                                       const Eigen::Vector3d& body_rate_deg_s) {
    return {AttitudeMode::tumble, initial_body_to_eci, body_rate_deg_s, {}};
  }
  [[nodiscard]] static Attitude from_file(std::shared_ptr<const AttitudeHistory> history) {
    return {AttitudeMode::file, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(), std::move(history)};
  }
};

// Throws hh::InputError when the quaternion's norm is not within 1e-3 of 1 or a rate is not finite, or a file
// attitude has no history.
void validate(const Attitude& attitude);

struct OrbitState {
  Eigen::Vector3d position_eci_m;
  Eigen::Vector3d velocity_eci_m_s;
};

// Position and velocity `seconds_since_epoch` after the epoch (elements must be valid).
[[nodiscard]] OrbitState propagate(const OrbitElements& elements, double seconds_since_epoch);

// What an orbit field is generated along: Keplerian elements, or a TLE propagated by SGP4.
class OrbitPropagator {
 public:
  // Throws hh::InputError for invalid elements (validate()).
  explicit OrbitPropagator(const OrbitElements& elements);
  explicit OrbitPropagator(const Tle& tle);

  [[nodiscard]] ModelTime epoch() const;
  // The state in the orbit's inertial frame (ECI of date, or TEME) `seconds_since_epoch` after the epoch, in m
  // and m/s. Throws hh::InputError naming the SGP4 error and the time from the epoch when SGP4 has no state.
  [[nodiscard]] OrbitState state(double seconds_since_epoch) const;

  [[nodiscard]] const OrbitElements* elements() const { return std::get_if<OrbitElements>(&source_); }
  [[nodiscard]] const Sgp4* sgp4() const { return std::get_if<Sgp4>(&source_); }

 private:
  std::variant<OrbitElements, Sgp4> source_;
};

struct OrbitFieldSample {
  double t_s = 0;  // since the start of the run
  std::chrono::system_clock::time_point utc{};
  double decimal_year = 0;
  double lat_deg = 0, lon_deg = 0, height_m = 0;  // geodetic, WGS84
  Eigen::Vector3d position_eci_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_eci_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d field_ned_uT = Eigen::Vector3d::Zero();   // north, east, down
  Eigen::Vector3d field_body_uT = Eigen::Vector3d::Zero();  // what the cage must reproduce
};

// How an orbit is sampled and replayed: orbit time advances step_s per point while the cage holds each point
// for playback_step_s, so a 5700 s orbit at step_s = 10 s plays in 570 s with playback_step_s = 1 s.
struct OrbitSampling {
  double duration_s = 0;
  double step_s = 0;
  double playback_step_s = 0;

  // Orbit seconds per cage second.
  [[nodiscard]] double time_compression() const { return step_s / playback_step_s; }
  [[nodiscard]] std::size_t point_count() const;  // t = 0, step_s, ... ≤ duration_s
  [[nodiscard]] double playback_duration_s() const { return static_cast<double>(point_count()) * playback_step_s; }
};
// Throws hh::InputError when step_s or playback_step_s is not > 0, duration_s is not >= 0, or there would be
// more than 10 million points.
void validate(const OrbitSampling& sampling);

// Samples at t = 0, step_s, 2·step_s, ... up to and including duration_s, starting at `start` (which may
// differ from the orbit's epoch). Throws hh::InputError for invalid elements or attitude, step_s ≤ 0,
// duration_s < 0, more than 10 million points, an SGP4 error at a sample (naming its time), a sample outside a
// file attitude's span, or (with Extrapolation::refuse) a point outside the model's stated time or height range.
[[nodiscard]] std::vector<OrbitFieldSample> generate_orbit_field(
    const OrbitPropagator& orbit, const Attitude& attitude, const MagneticFieldModel& model, const ModelTime& start,
    double duration_s, double step_s, Extrapolation extrapolation = Extrapolation::refuse,
    const PolarMotion& polar_motion = {});
[[nodiscard]] std::vector<OrbitFieldSample> generate_orbit_field(
    const OrbitElements& elements, const Attitude& attitude, const MagneticFieldModel& model, const ModelTime& start,
    double duration_s, double step_s, Extrapolation extrapolation = Extrapolation::refuse);

}  // namespace hh::scenarios
