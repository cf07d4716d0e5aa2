// SPDX-License-Identifier: MIT
#include "scenarios/orbit_toml.hpp"

#include <cmath>
#include <filesystem>
#include <string>

#include <fmt/format.h>

#include "common/errors.hpp"

namespace hh::scenarios {
namespace {

// A path in a scenario, relative to the scenario file's directory.
std::filesystem::path beside(const TomlSection& section, const std::string& path) {
  const std::filesystem::path p(path);
  return p.is_absolute() ? p : std::filesystem::path(section.file_name()).parent_path() / p;
}

Attitude attitude_file(const TomlSection& section, std::string_view key, const std::string& path) {
  if (path.empty()) section.fail(key, "an attitude file needs its path: \"file:adcs.csv\"");
  try {
    return Attitude::from_file(std::make_shared<const AttitudeHistory>(AttitudeHistory::read(beside(section, path))));
  } catch (const InputError& e) {
    section.fail(key, e.what());
  }
}

Attitude parse_attitude(const TomlSection& orbit) {
  if (!orbit.has("attitude")) return Attitude::nadir();
  if (orbit.type_of("attitude") == "string") {
    const std::string text = orbit.string("attitude");
    if (text.rfind("file:", 0) == 0) return attitude_file(orbit, "attitude", text.substr(5));
    const std::string mode = orbit.choice("attitude", {"inertial", "nadir", "tumble"});
    if (mode == "tumble")
      orbit.fail("attitude",
                 "tumble needs a table: { mode = \"tumble\", initial_quaternion = [w, x, y, z], "
                 "body_rate_deg_s = [x, y, z] }");
    return mode == "inertial" ? Attitude::inertial() : Attitude::nadir();
  }
  const TomlSection table = orbit.section("attitude");
  const std::string mode = table.choice("mode", {"inertial", "nadir", "tumble", "file"});
  if (mode == "file") {
    const std::string path = table.string("path");
    table.reject_unknown();
    return attitude_file(table, "path", path);
  }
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

namespace {

// The TLE of an orbit table, from `tle` (the text) or `tle_file`; the Kepler keys do not apply beside it.
Tle parse_tle_key(const TomlSection& orbit) {
  if (orbit.has("tle") && orbit.has("tle_file")) orbit.fail("tle_file", "give one of tle and tle_file");
  for (const char* key : {"altitude_km", "semi_major_axis_km", "eccentricity", "inclination_deg", "raan_deg",
                          "arg_perigee_deg", "mean_anomaly_deg", "epoch", "j2"})
    if (orbit.has(key)) orbit.fail(key, "does not apply with a TLE: the TLE gives the orbit and its epoch");
  const std::string key = orbit.has("tle") ? "tle" : "tle_file";
  const std::string value = orbit.string(key);
  try {
    return key == "tle" ? parse_tle_text(value, "tle") : read_tle_file(beside(orbit, value));
  } catch (const InputError& e) {
    orbit.fail(key, e.what());
  }
}

PolarMotion parse_polar_motion(const TomlSection& orbit) {
  if (!orbit.has("polar_motion_arcsec")) return {};
  const auto v = orbit.numbers("polar_motion_arcsec");
  if (v.size() != 2) orbit.fail("polar_motion_arcsec", fmt::format("must be [xp, yp], got {} numbers", v.size()));
  const PolarMotion p{v[0], v[1]};
  try {
    validate(p);
  } catch (const InputError& e) {
    orbit.fail("polar_motion_arcsec", e.what());
  }
  return p;
}

}  // namespace

OrbitSpec parse_orbit_spec(const TomlSection& orbit) {
  OrbitSpec spec;
  spec.polar_motion = parse_polar_motion(orbit);
  if (orbit.has("tle") || orbit.has("tle_file")) {
    spec.tle = parse_tle_key(orbit);
    spec.attitude = parse_attitude(orbit);
    orbit.reject_unknown();
    return spec;
  }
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
