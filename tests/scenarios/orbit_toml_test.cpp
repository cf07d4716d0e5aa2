// SPDX-License-Identifier: MIT
#include "scenarios/orbit_toml.hpp"

#include <catch2/catch.hpp>

#include "common/errors.hpp"
#include "common/toml_config.hpp"
#include "run_process.hpp"

using namespace hh::scenarios;
using Catch::Matchers::Contains;

namespace {
OrbitSpec parse(const std::string& text) {
  const auto doc = hh::TomlDocument::parse(text, "scenario.toml");
  return parse_orbit_spec(doc.root().section("orbit"));
}
}  // namespace

TEST_CASE("an orbit table gives elements and attitude, omitted keys take their defaults", "[orbit][toml]") {
  const OrbitSpec full = parse(R"(
[orbit]
semi_major_axis_km = 7000
eccentricity = 0.001
inclination_deg = 98
raan_deg = 10
arg_perigee_deg = 20
mean_anomaly_deg = 30
epoch = "2026-05-01T06:00:00Z"
j2 = true
attitude = { mode = "tumble", initial_quaternion = [0, 1, 0, 0], body_rate_deg_s = [0.5, 0, -1] }
)");
  const OrbitElements& e = full.elements;
  CHECK(e.semi_major_axis_m == 7000e3);
  CHECK(e.eccentricity == 0.001);
  CHECK(e.inclination_deg == 98);
  CHECK(e.raan_deg == 10);
  CHECK(e.arg_perigee_deg == 20);
  CHECK(e.mean_anomaly_deg == 30);
  CHECK(utc_text(e.epoch) == "2026-05-01T06:00:00.000Z");
  CHECK(e.j2_secular);
  CHECK(full.attitude.mode == AttitudeMode::tumble);
  CHECK(full.attitude.initial_body_to_eci.x() == 1);
  CHECK(full.attitude.body_rate_deg_s == Eigen::Vector3d(0.5, 0, -1));

  const OrbitSpec brief = parse("[orbit]\naltitude_km = 500\ninclination_deg = 97.4\nepoch = 2025.5\n");
  CHECK(brief.elements.semi_major_axis_m == 6378137.0 + 500e3);
  CHECK(brief.elements.eccentricity == 0);
  CHECK(brief.elements.raan_deg == 0);
  CHECK(brief.elements.epoch.decimal_year == 2025.5);
  CHECK_FALSE(brief.elements.j2_secular);
  CHECK(brief.attitude.mode == AttitudeMode::nadir);
  CHECK(parse("[orbit]\naltitude_km = 500\ninclination_deg = 0\nepoch = 2026\nattitude = \"inertial\"\n")
            .attitude.mode == AttitudeMode::inertial);
}

TEST_CASE("orbit table errors name the file, line and key", "[orbit][toml]") {
  const std::string head = "[orbit]\ninclination_deg = 97.4\nepoch = \"2025-08-01\"\n";
  CHECK_THROWS_WITH(parse(head + "altitude_km = 500\nraan = 3\n"),
                    Contains("scenario.toml:5: unknown key 'orbit.raan'"));
  CHECK_THROWS_WITH(parse(head + "altitude_km = 500\nsemi_major_axis_km = 7000\n"),
                    Contains("exactly one of altitude_km and semi_major_axis_km"));
  CHECK_THROWS_WITH(parse(head), Contains("exactly one of altitude_km and semi_major_axis_km"));
  CHECK_THROWS_WITH(parse(head + "altitude_km = 500\neccentricity = 1.2\n"),
                    Contains("scenario.toml:5: key 'orbit.eccentricity': must be in [0, 1), got 1.2"));
  CHECK_THROWS_WITH(parse(head + "altitude_km = 500\neccentricity = -0.01\n"), Contains("orbit.eccentricity"));
  CHECK_THROWS_WITH(parse(head + "semi_major_axis_km = 7000\neccentricity = 0.2\n"),
                    Contains("scenario.toml:4: key 'orbit.semi_major_axis_km'") && Contains("below the surface"));
  CHECK_THROWS_WITH(parse("[orbit]\naltitude_km = 500\ninclination_deg = 200\nepoch = 2025.5\n"),
                    Contains("scenario.toml:3: key 'orbit.inclination_deg'"));
  CHECK_THROWS_WITH(parse("[orbit]\naltitude_km = 500\ninclination_deg = 97\n"),
                    Contains("'orbit.epoch': is required"));
  CHECK_THROWS_WITH(parse("[orbit]\naltitude_km = 500\ninclination_deg = 97\nepoch = 2025-08-01T00:00:00Z\n"),
                    Contains("scenario.toml:4") && Contains("quoted string"));
  CHECK_THROWS_WITH(parse("[orbit]\naltitude_km = 500\ninclination_deg = 97\nepoch = \"2025-02-30\"\n"),
                    Contains("scenario.toml:4: key 'orbit.epoch'") && Contains("no such calendar date"));
  CHECK_THROWS_WITH(parse(head + "altitude_km = 500\nattitude = \"spinning\"\n"),
                    Contains("'spinning' is not one of: inertial, nadir, tumble"));
  CHECK_THROWS_WITH(parse(head + "altitude_km = 500\nattitude = \"tumble\"\n"), Contains("tumble needs a table"));
  CHECK_THROWS_WITH(parse(head + "altitude_km = 500\n[orbit.attitude]\nmode = \"tumble\"\n"
                                 "initial_quaternion = [2, 0, 0, 0]\nbody_rate_deg_s = [0, 0, 1]\n"),
                    Contains("scenario.toml:7: key 'orbit.attitude.initial_quaternion'") && Contains("norm is 2"));
  CHECK_THROWS_WITH(parse(head + "altitude_km = 500\n[orbit.attitude]\nmode = \"tumble\"\n"
                                 "initial_quaternion = [1, 0, 0]\nbody_rate_deg_s = [0, 0, 1]\n"),
                    Contains("must have 4 numbers [w, x, y, z], got 3"));
  CHECK_THROWS_WITH(parse(head + "altitude_km = 500\n[orbit.attitude]\nmode = \"nadir\"\nrate = 3\n"),
                    Contains("scenario.toml:7: unknown key 'orbit.attitude.rate'"));
}

TEST_CASE("orbit sampling reads duration, step and playback step from the caller's table", "[orbit][toml]") {
  const auto doc =
      hh::TomlDocument::parse("duration_s = 5700\nstep_s = 10\nplayback_step_s = 0.5\nother = 1\n", "s.toml");
  const hh::TomlSection step = doc.root();
  const OrbitSampling s = parse_orbit_sampling(step);
  CHECK(s.duration_s == 5700);
  CHECK(s.step_s == 10);
  CHECK(s.playback_step_s == 0.5);
  CHECK(s.time_compression() == 20);
  // Keys it does not read are the caller's to check.
  CHECK_THROWS_WITH(step.reject_unknown(), Contains("s.toml:4: unknown key 'other'"));

  const auto real_time = hh::TomlDocument::parse("duration_s = 60\nstep_s = 2\n", "s.toml");
  CHECK(parse_orbit_sampling(real_time.root()).playback_step_s == 2);
  const auto bad = hh::TomlDocument::parse("duration_s = 60\nstep_s = 0\n", "s.toml");
  CHECK_THROWS_WITH(parse_orbit_sampling(bad.root()), Contains("s.toml:2: key 'step_s': must be > 0"));
}

namespace {
const std::string kIss =
    "1 99900U 98067ZZ  25213.50000000  .00016717  00000-0  30057-3 0  9995\n"
    "2 99900  51.6400 120.5000 0005000  90.0000 270.0000 15.50000000512342";
}  // namespace

TEST_CASE("an orbit table takes a TLE, as text or a file beside the scenario, with polar motion",
          "[orbit][toml][tle]") {
  const OrbitSpec spec =
      parse("[orbit]\ntle = \"\"\"\nISS-LIKE\n" + kIss + "\"\"\"\npolar_motion_arcsec = [0.1, 0.3]\n");
  REQUIRE(spec.tle);
  CHECK(spec.tle->name == "ISS-LIKE");
  CHECK(spec.tle->satellite_number == 99900);
  CHECK(spec.polar_motion.xp_arcsec == 0.1);
  CHECK(spec.polar_motion.yp_arcsec == 0.3);
  CHECK(spec.propagator().sgp4() != nullptr);
  CHECK(spec.attitude.mode == AttitudeMode::nadir);

  const hh::test::TempDir tmp;
  tmp.write("iss.tle", kIss + "\n");
  tmp.write("adcs.csv", "t_s,qw,qx,qy,qz\n0,1,0,0,0\n600,0,0,0,1\n");
  const std::string scenario =
      tmp.write("s.toml", "[orbit]\ntle_file = \"iss.tle\"\nattitude = { mode = \"file\", path = \"adcs.csv\" }\n");
  const auto doc = hh::TomlDocument::load(scenario);
  const OrbitSpec beside = parse_orbit_spec(doc.root().section("orbit"));
  REQUIRE(beside.tle);
  CHECK(beside.tle->line2 == kIss.substr(70));
  CHECK(beside.attitude.mode == AttitudeMode::file);
  CHECK(beside.attitude.history->rows() == 2);
  const auto doc2 =
      hh::TomlDocument::load(tmp.write("t.toml", "[orbit]\ntle_file = \"iss.tle\"\nattitude = \"file:adcs.csv\"\n"));
  CHECK(parse_orbit_spec(doc2.root().section("orbit")).attitude.history->file_name() == tmp.path() + "/adcs.csv");
}

TEST_CASE("a bad TLE, a Kepler key beside a TLE, a bad attitude file: refused with file, line and key",
          "[orbit][toml][tle][hostile]") {
  std::string bad = kIss;
  bad[68] = '0';  // line 1's checksum
  CHECK_THROWS_WITH(parse("[orbit]\n\ntle = \"\"\"\n" + bad + "\"\"\"\n"),
                    Contains("scenario.toml:3: key 'orbit.tle': tle:1: TLE line 1, column 69: checksum 0"));
  CHECK_THROWS_WITH(parse("[orbit]\ntle = \"\"\"\n" + kIss + "\"\"\"\ninclination_deg = 97\n"),
                    Contains("scenario.toml:5: key 'orbit.inclination_deg': does not apply with a TLE"));
  CHECK_THROWS_WITH(parse("[orbit]\ntle = \"\"\"\n" + kIss + "\"\"\"\ntle_file = \"x.tle\"\n"),
                    Contains("key 'orbit.tle_file': give one of tle and tle_file"));
  CHECK_THROWS_WITH(parse("[orbit]\ntle = \"\"\"\n" + kIss + "\"\"\"\nmystery = 1\n"),
                    Contains("unknown key 'orbit.mystery'"));
  CHECK_THROWS_WITH(parse("[orbit]\ntle_file = \"/nonexistent.tle\"\n"), Contains("key 'orbit.tle_file'"));
  CHECK_THROWS_WITH(parse("[orbit]\ntle = \"\"\"\n" + kIss + "\"\"\"\npolar_motion_arcsec = [2, 0]\n"),
                    Contains("key 'orbit.polar_motion_arcsec': polar motion"));
  CHECK_THROWS_WITH(parse("[orbit]\ntle = \"\"\"\n" + kIss + "\"\"\"\nattitude = \"file:\"\n"),
                    Contains("key 'orbit.attitude': an attitude file needs its path"));
  const hh::test::TempDir tmp;
  tmp.write("bad.csv", "t_s,qw,qx,qy,qz\n0,1,0,0,0\n0,1,0,0,0\n");
  const auto doc = hh::TomlDocument::load(
      tmp.write("s.toml", "[orbit]\ntle = \"\"\"\n" + kIss + "\"\"\"\nattitude = \"file:bad.csv\"\n"));
  CHECK_THROWS_WITH(parse_orbit_spec(doc.root().section("orbit")),
                    Contains("s.toml:5: key 'orbit.attitude': " + tmp.path() + "/bad.csv:3: time 0 s is not after"));
}
