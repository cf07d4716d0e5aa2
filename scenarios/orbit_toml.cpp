// SPDX-License-Identifier: MIT
#include "scenarios/orbit_toml.hpp"

#include <cmath>
#include <string>

#include <fmt/format.h>

#include "common/errors.hpp"

namespace hh::scenarios {
namespace {

Attitude parse_attitude(const TomlSection& orbit) {
  if (!orbit.has("attitude")) return Attitude::nadir();
  if (orbit.type_of("attitude") == "string") {
    const std::string mode = orbit.choice("attitude", {"inertial", "nadir", "tumble"});
    if (mode == "tumble")
      orbit.fail("attitude",
                 "tumble needs a table: { mode = \"tumble\", initial_quaternion = [w, x, y, z], "
                 "body_rate_deg_s = [x, y, z] }");
    return mode == "inertial" ? Attitude::inertial() : Attitude::nadir();
  }
  const TomlSection table = orbit.section("attitude");
  const std::string mode = table.choice("mode", {"inertial", "nadir", "tumble"});
  Attitude attitude{attitude_mode_from_string(mode), Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(), {}};
  if (attitude.mode == AttitudeMode::tumble) {
    const auto q = table.numbers("initial_quaternion");
    if (q.size() != 4)
      table.fail("initial_quaternion", fmt::format("must have 4 numbers [w, x, y, z], got {}", q.size()));
    const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(std::abs(norm - 1.0) <= 1e-3))
      table.fail("initial_quaternion", fmt::format("must be a unit quaternion, its norm is {}", norm));
    attitude.initial_body_to_eci = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
    const auto w = table.vec3("body_rate_deg_s");
    attitude.body_rate_deg_s = Eigen::Vector3d(w[0], w[1], w[2]);
  }
  table.reject_unknown();
  return attitude;
}

}  // namespace

ModelTime parse_time_key(const TomlSection& section, std::string_view key) {
  const std::string_view type = section.type_of(key);
  if (type == "integer" || type == "floating-point") {
    const double year = section.number(key);
    try {
      return time_from_decimal_year(year);
    } catch (const InputError& e) {
      section.fail(key, e.what());
    }
  }
  if (type == "date" || type == "date-time" || type == "time")
    section.fail(key, "write the time as a quoted string, e.g. \"2025-08-01T00:00:00Z\", or a decimal year");
  const std::string text = section.string(key);
  try {
    return parse_time(text);
  } catch (const InputError& e) {
    section.fail(key, e.what());
  }
}

OrbitSpec parse_orbit_spec(const TomlSection& orbit) {
  OrbitSpec spec;
  OrbitElements& e = spec.elements;
  const bool has_altitude = orbit.has("altitude_km");
  const bool has_axis = orbit.has("semi_major_axis_km");
  if (has_altitude == has_axis)
    orbit.fail(has_axis ? "semi_major_axis_km" : "altitude_km",
               "give exactly one of altitude_km and semi_major_axis_km");
  const std::string size_key = has_altitude ? "altitude_km" : "semi_major_axis_km";
  e.semi_major_axis_m = has_altitude ? earth_equatorial_radius_m() + orbit.number("altitude_km") * 1e3
                                     : orbit.number("semi_major_axis_km") * 1e3;
  e.eccentricity = orbit.number_or("eccentricity", 0.0);
  if (!(e.eccentricity >= 0 && e.eccentricity < 1))
    orbit.fail("eccentricity", fmt::format("must be in [0, 1), got {}", e.eccentricity));
  e.inclination_deg = orbit.number_in("inclination_deg", 0.0, 180.0);
  e.raan_deg = orbit.number_or("raan_deg", 0.0);
  e.arg_perigee_deg = orbit.number_or("arg_perigee_deg", 0.0);
  e.mean_anomaly_deg = orbit.number_or("mean_anomaly_deg", 0.0);
  e.epoch = parse_time_key(orbit, "epoch");
  e.j2_secular = orbit.boolean_or("j2", false);
  try {
    validate(e);  // what is left: the perigee against the surface, a non-positive axis
  } catch (const InputError& error) {
    orbit.fail(size_key, error.what());
  }
  spec.attitude = parse_attitude(orbit);
  orbit.reject_unknown();
  return spec;
}

OrbitSampling parse_orbit_sampling(const TomlSection& section) {
  OrbitSampling s;
  s.duration_s = section.positive_number("duration_s");
  s.step_s = section.positive_number("step_s");
  s.playback_step_s = section.has("playback_step_s") ? section.positive_number("playback_step_s") : s.step_s;
  try {
    validate(s);
  } catch (const InputError& error) {
    section.fail("step_s", error.what());
  }
  return s;
}

}  // namespace hh::scenarios
