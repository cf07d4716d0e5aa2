// SPDX-License-Identifier: MIT
// Scenario files: parsing with file:line refusals, and the expansion into set points.
#include <cmath>
#include <set>

#include <catch2/catch.hpp>

#include "common/errors.hpp"
#include "scenarios/orbit.hpp"
#include "scenarios/scenario.hpp"
#include "scenarios/sphere_sweep.hpp"

using namespace hh::scenarios;
using Catch::Matchers::Contains;

namespace {
const std::string kHead = R"(
[campaign]
name = "t"
sample_rate_Hz = 20
[campaign.defaults]
settle_s = 0.1
dwell_s = 0.5
[campaign.sensors.rm3100]
cycle_count = 200
[campaign.sensors.mmc5983]
bandwidth_Hz = 200
)";
Scenario parse(const std::string& steps) { return parse_scenario(kHead + steps, "t.toml"); }
}  // namespace

TEST_CASE("Fibonacci lattice: unit vectors, balanced, and an even hold-out subset", "[scenarios][sweep]") {
  const auto d = fibonacci_lattice(500);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (const auto& v : d) {
    CHECK(v.norm() == Approx(1.0).epsilon(1e-14));
    sum += v;
    second += v * v.transpose() / 500.0;
  }
  CHECK(sum.norm() / 500 < 2e-3);                                                  // centred
  CHECK((second - Eigen::Matrix3d::Identity() / 3).cwiseAbs().maxCoeff() < 2e-3);  // isotropic
  const auto mask = holdout_mask(500, 0.2);
  CHECK(std::count(mask.begin(), mask.end(), true) == 100);
  Eigen::Vector3d held = Eigen::Vector3d::Zero();
  for (int i = 0; i < 500; ++i)
    if (mask[static_cast<std::size_t>(i)]) held += d[static_cast<std::size_t>(i)];
  CHECK(held.norm() / 100 < 0.02);  // the hold-out points are spread over the sphere too
}

TEST_CASE("the low-slew order visits every direction once with mostly short hops", "[scenarios][sweep]") {
  const auto d = fibonacci_lattice(500);
  const auto order = low_slew_order(d);
  CHECK(std::set<int>(order.begin(), order.end()).size() == 500);
  double lattice_order = 0, ours = 0;
  for (std::size_t i = 1; i < 500; ++i) {
    lattice_order += (d[i] - d[i - 1]).norm();
    ours += (d[static_cast<std::size_t>(order[i])] - d[static_cast<std::size_t>(order[i - 1])]).norm();
  }
  // The lattice's own order jumps by the golden angle in longitude; the tour is several times shorter.
  CHECK(ours < lattice_order / 3);
}

TEST_CASE("every step kind expands to its set points", "[scenarios]") {
  const Scenario s = parse(R"(
[[step]]
kind = "null"
[[step]]
kind = "setpoints"
fields_uT = [[10, 0, 0], [0, -20, 5]]
[[step]]
kind = "sphere_sweep"
directions = 50
magnitude_uT = 45
holdout = 0.2
samples = 4
[[step]]
kind = "magnitude_steps"
direction = [1, 1, 0]
magnitudes_uT = [10, 30]
[[step]]
kind = "axis_sweeps"
magnitude_uT = 40
)");
  CHECK(s.name == "t");
  CHECK(s.sensors.size() == 2);
  CHECK(s.sensors[0].sensor == hh::SensorKind::rm3100);
  CHECK(s.sensors[1].bandwidth_Hz == 200);
  REQUIRE(s.setpoints.size() == 1 + 2 + 50 + 2 + 6);
  CHECK(s.setpoints[0].field_uT.norm() == 0);
  CHECK(s.setpoints[0].samples == 10);  // dwell 0.5 s at 20 Hz
  CHECK(s.setpoints[2].field_uT == Eigen::Vector3d(0, -20, 5));
  int fit = 0, holdout = 0;
  for (const auto& p : s.setpoints)
    if (p.step_kind == hh::StepKind::sphere_sweep) {
      CHECK(p.field_uT.norm() == Approx(45));
      CHECK(p.samples == 4);
      (p.role == hh::SetpointRole::fit ? fit : holdout)++;
    }
  CHECK(fit == 40);
  CHECK(holdout == 10);
  CHECK(s.setpoints[54].field_uT.isApprox(Eigen::Vector3d(30 / std::sqrt(2.0), 30 / std::sqrt(2.0), 0)));
  CHECK(s.setpoints.back().field_uT == Eigen::Vector3d(0, 0, -40));
  CHECK_THAT(s.setpoints[3].origin, Contains("t.toml:") && Contains("step 3, sphere_sweep"));
}

TEST_CASE("ambient checks bracket the campaign and recur every N set points", "[scenarios]") {
  const Scenario s = parse(R"(
[[step]]
kind = "ambient_check"
every = 4
[[step]]
kind = "setpoints"
fields_uT = [[1,0,0],[2,0,0],[3,0,0],[4,0,0],[5,0,0],[6,0,0],[7,0,0],[8,0,0],[9,0,0]]
)");
  std::string pattern;
  for (const auto& p : s.setpoints) pattern += p.coils_off ? 'A' : 's';
  CHECK(pattern == "AssssAssssAsA");
}

TEST_CASE("an orbit replay becomes one set point per orbit step, held for the playback step", "[scenarios]") {
  const Scenario s = parse(R"(
[[step]]
kind = "orbit_replay"
duration_s = 600
step_s = 60
playback_step_s = 0.5
[step.orbit]
altitude_km = 500
inclination_deg = 97.4
epoch = "2025-08-01T00:00:00Z"
attitude = "nadir"
)");
  REQUIRE(s.setpoints.size() == 11);
  CHECK(s.setpoints[3].orbit_t_s == 180.0);
  CHECK(s.setpoints[3].dwell_s == Approx(0.4));  // the playback step less the settle time (0.1 s)
  CHECK(s.setpoints[3].role == hh::SetpointRole::orbit);
  for (const auto& p : s.setpoints) CHECK((p.field_uT.norm() > 15 && p.field_uT.norm() < 55));
  REQUIRE(s.model_epoch);
  CHECK(*s.model_epoch == 2025.0);
}

TEST_CASE("an orbit replay from a TLE starts at its epoch and follows SGP4", "[scenarios][tle]") {
  const Scenario s = parse(R"(
[[step]]
kind = "orbit_replay"
duration_s = 5580
step_s = 60
playback_step_s = 0.5
[step.orbit]
tle = """
ISS-LIKE
1 99900U 98067ZZ  25213.50000000  .00016717  00000-0  30057-3 0  9995
2 99900  51.6400 120.5000 0005000  90.0000 270.0000 15.50000000512342"""
attitude = "inertial"
)");
  REQUIRE(s.setpoints.size() == 94);
  CHECK(s.setpoints.back().orbit_t_s == 5580.0);
  for (const auto& p : s.setpoints) CHECK((p.field_uT.norm() > 18 && p.field_uT.norm() < 60));
  // The same field as harness orbit gives along that TLE (OrbitPropagator over SGP4, inertial body = TEME).
  const auto tle = parse_tle("1 99900U 98067ZZ  25213.50000000  .00016717  00000-0  30057-3 0  9995",
                             "2 99900  51.6400 120.5000 0005000  90.0000 270.0000 15.50000000512342");
  const OrbitPropagator orbit(tle);
  const auto direct =
      generate_orbit_field(orbit, Attitude::inertial(), MagneticFieldModel::open(), orbit.epoch(), 5580, 60);
  REQUIRE(direct.size() == s.setpoints.size());
  CHECK(s.setpoints[40].field_uT.isApprox(direct[40].field_body_uT, 1e-12));
}

TEST_CASE("a sweep at the model's magnitude uses the field at the lab", "[scenarios]") {
  const Scenario s = parse(R"(
[[step]]
kind = "sphere_sweep"
directions = 20
magnitude = "model"
lat_deg = -34.92
lon_deg = -57.95
date = "2025-08-01"
)");
  // La Plata, 2025-08-01: total 22611.5 nT (NOAA's WMM2025 calculator).
  CHECK(s.setpoints[0].field_uT.norm() == Approx(22.6115).margin(1e-4));
}

TEST_CASE("bad scenarios are refused naming file, line and key", "[scenarios]") {
  struct Case {
    std::string text, message;
  };
  const std::vector<Case> cases = {
      {kHead + "[[step]]\nkind = \"null\"\ncolour = 3\n", "t.toml:14: unknown key 'step[0].colour'"},
      {kHead + "[[step]]\nkind = \"twirl\"\n", "t.toml:13: key 'step[0].kind': 'twirl' is not one of"},
      {kHead + "[[step]]\nkind = \"sphere_sweep\"\ndirections = \"many\"\nmagnitude_uT = 3\n",
       "t.toml:14: key 'step[0].directions': must be an integer"},
      {kHead + "[[step]]\nkind = \"sphere_sweep\"\ndirections = 30\n", "key 'step[0].magnitude_uT': is required"},
      {kHead + "[[step]]\nkind = \"null\"\nsamples = 100\n", "100 samples at 20 Hz take 5 s, longer than the dwell"},
      {kHead + "[campaign.sensors.hmc5883]\n[[step]]\nkind = \"null\"\n",
       "key 'campaign.sensors.hmc5883': is not a sensor"},
      {kHead + "[campaign.thresholds.rm3100]\nvector_rms = 1\n[[step]]\nkind = \"null\"\n",
       "'campaign.thresholds.rm3100.vector_rms': is not a threshold"},
      {kHead, "key 'step': is required"},
      {kHead + "[[step]]\nkind = \"orbit_replay\"\nduration_s = 60\nstep_s = 10\n[step.orbit]\naltitude_km = "
               "500\ninclination_deg = 97\neccentricity = 1.2\nepoch = 2025.5\n",
       "eccentricity"},
  };
  for (const auto& c : cases) {
    INFO(c.message);
    CHECK_THROWS_WITH(parse_scenario(c.text, "t.toml"), Contains(c.message));
    CHECK_THROWS_AS(parse_scenario(c.text, "t.toml"), hh::InputError);
  }
}

TEST_CASE("numbers are range-checked before any narrowing, at the key's own line", "[scenarios][hostile]") {
  // Issue 15: cycle_count = 4294967496 became 200, address = 4294967328 became 0x20, sample_rate_Hz = 1e12 one
  // sample per set point; a negative threshold was accepted; errors in [campaign.defaults] were reported at the
  // first [[step]]; settle_s = 1e300 planned a campaign that never ends.
  const std::string sensors_at = "[campaign]\nname = \"t\"\nsample_rate_Hz = 20\n[campaign.sensors.rm3100]\n";
  const std::string step = "[[step]]\nkind = \"null\"\n";
  struct Case {
    std::string text, message;
  };
  const std::vector<Case> cases = {
      {sensors_at + "cycle_count = 4294967496\n" + step, "t.toml:5: key 'campaign.sensors.rm3100.cycle_count'"},
      {sensors_at + "address = 4294967328\n" + step, "t.toml:5: key 'campaign.sensors.rm3100.address'"},
      {"[campaign]\nname = \"t\"\nsample_rate_Hz = 1e12\n[campaign.sensors.rm3100]\n" + step,
       "t.toml:3: key 'campaign.sample_rate_Hz': must be in [0.001, 10000] Hz, got 1e+12"},
      {"[campaign]\nname = \"t\"\nsample_rate_Hz = 1e-300\n[campaign.sensors.rm3100]\n" + step,
       "key 'campaign.sample_rate_Hz': must be in"},
      {sensors_at + "[campaign.thresholds.rm3100]\nvector_rms_uT = -1\n" + step,
       "t.toml:6: key 'campaign.thresholds.rm3100.vector_rms_uT': must be in [0,"},
      {sensors_at + "[campaign.thresholds.rm3100]\ncoverage_min = 1.5\n" + step,
       "key 'campaign.thresholds.rm3100.coverage_min': must be in [0"},
      {sensors_at + "[campaign.defaults]\nsettle_s = -1\n" + step, "t.toml:6: key 'campaign.defaults.settle_s'"},
      {sensors_at + "[campaign.defaults]\nsettle_s = 1e300\n" + step,
       "t.toml:6: key 'campaign.defaults.settle_s': must be in [0"},
      {sensors_at + "[campaign.defaults]\ndwell_s = 0\n" + step, "t.toml:6: key 'campaign.defaults.dwell_s'"},
      {sensors_at + "[[step]]\nkind = \"null\"\nsettle_s = 1e300\n", "t.toml:7: key 'step[0].settle_s'"},
      {sensors_at + "[campaign.defaults]\ndwell_s = 86400\n" + step,
       "86400 s at 20 Hz is 1.728e+06 samples per set point"},
      // 1000 directions of a day each: about 1000 days.
      {sensors_at + "[campaign.defaults]\nsettle_s = 86000\ndwell_s = 1\n[[step]]\nkind = \"sphere_sweep\"\n"
                    "directions = 1000\nmagnitude_uT = 40\n",
       "the campaign's settle and dwell add up to"},
  };
  for (const auto& c : cases) {
    INFO(c.message);
    CHECK_THROWS_WITH(parse_scenario(c.text, "t.toml"), Contains(c.message));
    CHECK_THROWS_AS(parse_scenario(c.text, "t.toml"), hh::InputError);
  }
  // Within the bounds: accepted, and the planned duration is what the runner prints before it starts.
  const Scenario ok =
      parse_scenario(sensors_at + "[campaign.defaults]\nsettle_s = 2\ndwell_s = 1\n" + step, "t.toml");
  CHECK(ok.planned_s() == Approx(3.0 * static_cast<double>(ok.setpoints.size())));
}
