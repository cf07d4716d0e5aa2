// SPDX-License-Identifier: MIT
#pragma once
// Orbits as scenario files embed them. An orbit table holds a TLE (propagated by SGP4):
//
//   [steps.orbit]
//   tle = """                          # the element set itself (a title line first is allowed), or
//   1 25544U 98067A   25213.50000000  .00016717  00000+0  30057-3 0  9997
//   2 25544  51.6400 120.5000 0005000  90.0000 270.0000 15.50000000512345"""
//   # tle_file = "iss.tle"             # a TLE file, relative to the scenario file's directory
//   polar_motion_arcsec = [0.1, 0.3]   # optional, [xp, yp] (IERS Bulletin A), both orbit forms; default [0, 0]
//   attitude = "nadir"                 # as below
//
// or Keplerian elements:
//
//   [steps.orbit]                      # whatever the caller names it
//   altitude_km = 500                  # above the WGS84 equatorial radius; or semi_major_axis_km (one of them)
//   eccentricity = 0.0                 # default 0
//   inclination_deg = 97.4
//   raan_deg = 0.0                     # default 0
//   arg_perigee_deg = 0.0              # default 0
//   mean_anomaly_deg = 0.0             # at the epoch, default 0
//   epoch = "2025-08-01T00:00:00Z"     # required: a quoted date, date-time (UTC) or a decimal year number
//   j2 = false                         # secular J2 drift of RAAN and perigee, default false
//   attitude = "nadir"                 # inertial | nadir | tumble (default nadir), or for tumble a table:
//   # attitude = { mode = "tumble", initial_quaternion = [1, 0, 0, 0], body_rate_deg_s = [0, 0, 3] }
//   # attitude = "file:adcs.csv"       # an attitude history (attitude_file.hpp), relative to the scenario's
//                                      # directory; or { mode = "file", path = "adcs.csv" }
//
// All errors are hh::InputError "FILE:LINE: key 'steps.orbit.eccentricity': ..."; a TLE's name its line and
// columns after the key.
#include <optional>
#include <string_view>

#include "common/toml_config.hpp"
#include "scenarios/orbit.hpp"

namespace hh::scenarios {

struct OrbitSpec {
  OrbitElements elements;  // the Kepler orbit, unless
  std::optional<Tle> tle;  // a TLE is given
  PolarMotion polar_motion;
  Attitude attitude;

  [[nodiscard]] OrbitPropagator propagator() const { return tle ? OrbitPropagator(*tle) : OrbitPropagator(elements); }
};

// Reads the whole table (and its attitude table) and rejects keys it does not know.
[[nodiscard]] OrbitSpec parse_orbit_spec(const TomlSection& orbit);

// A time key: a quoted string for parse_time() or a number (decimal year).
[[nodiscard]] ModelTime parse_time_key(const TomlSection& section, std::string_view key);

// Reads duration_s and step_s (required, > 0) and playback_step_s (default step_s) from a table that belongs
// to the caller: other keys are left for the caller's reject_unknown().
[[nodiscard]] OrbitSampling parse_orbit_sampling(const TomlSection& section);

}  // namespace hh::scenarios
