// SPDX-License-Identifier: MIT
#include "scenarios/orbit_toml.hpp"

#include <catch2/catch.hpp>

#include "common/errors.hpp"
#include "common/toml_config.hpp"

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
