// SPDX-License-Identifier: MIT
// Scenario files: parsing with file:line refusals, and the expansion into set points.
#include <chrono>
#include <cmath>
#include <numbers>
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

TEST_CASE("mains_Hz spreads a dwell's sample instants over whole mains periods", "[scenarios][mains]") {
  // 10 samples over 1 s at 50 Hz: 47 periods (of the counts in 43…50 sharing no factor with 10 — 43, 47, 49 — the
  // ones whose steps 0.3 and 0.7 of a period, 0.4 for the ripple, lie farthest from whole; 49 steps by −0.1, a slow
  // sweep), so sample k falls at phase 47·k/10 mod 1 of the mains: every tenth of a period once.
  const std::vector<double> t = sample_instants_s(10, 1.0, 50);
  REQUIRE(t.size() == 10);
  CHECK(t[0] == 0);
  CHECK(t[1] == Approx(47.0 / 500));
  // The validation campaign's 30 samples over 3 s: 139 periods (steps 19/30 and 8/30), not 149 (step −1/30).
  CHECK(sample_instants_s(30, 3.0, 50)[1] == Approx(139.0 / 1500));
  // Each third of that dwell sees the pickup nearly averaged too (under 15 % of its amplitude; 149 leaves 83 %).
  const std::vector<double> t30 = sample_instants_s(30, 3.0, 50);
  for (int third = 0; third < 3; ++third) {
    double s = 0, c = 0;
    for (int k = 10 * third; k < 10 * third + 10; ++k) {
      s += std::sin(2 * std::numbers::pi * 50 * t30[std::size_t(k)]) / 10;
      c += std::cos(2 * std::numbers::pi * 50 * t30[std::size_t(k)]) / 10;
    }
    CHECK(std::hypot(s, c) < 0.15);
  }
  std::set<int> phases;
  for (const double s : t) phases.insert(static_cast<int>(std::lround(10 * std::fmod(s * 50, 1.0))) % 10);
  CHECK(phases.size() == 10);
  // A 50 Hz pickup and its 100 Hz harmonic average out of the dwell mean exactly.
  double pickup = 0, ripple = 0;
  for (const double s : t) {
    pickup += std::sin(2 * std::numbers::pi * 50 * s + 0.3) / 10;
    ripple += std::sin(2 * std::numbers::pi * 100 * s + 1.1) / 10;
  }
  CHECK(std::abs(pickup) < 1e-12);
  CHECK(std::abs(ripple) < 1e-12);
  // Evenly 1/10 s apart (the old design), the same pickup aliases into a constant of the dwell.
  double aliased = 0;
  for (int k = 0; k < 10; ++k) aliased += std::sin(2 * std::numbers::pi * 50 * (k * 0.1) + 0.3) / 10;
  CHECK(std::abs(aliased) > 0.25);
  // No mains, or a dwell shorter than one period: evenly over the dwell.
  CHECK(sample_instants_s(4, 1.0, 0)[1] == Approx(0.25));
  CHECK(sample_instants_s(4, 0.01, 50)[1] == Approx(0.0025));
  CHECK(sample_instants_s(0, 1.0, 50).empty());
}

TEST_CASE("mains_Hz, sweep passes and the joint model's thresholds are checked", "[scenarios][mains]") {
  const std::string head = "[campaign]\nname = \"t\"\nsample_rate_Hz = 10\n";
  const std::string sensors = "[campaign.sensors.rm3100]\n";
  const std::string step = "[[step]]\nkind = \"null\"\n";
  CHECK(parse_scenario(head + sensors + step, "t.toml").mains_Hz == 50);  // the default
  CHECK(parse_scenario(head + "mains_Hz = 60\n" + sensors + step, "t.toml").mains_Hz == 60);
  CHECK(parse_scenario(head + "mains_Hz = 0\n" + sensors + step, "t.toml").mains_Hz == 0);
  CHECK_THROWS_WITH(parse_scenario(head + "mains_Hz = 55\n" + sensors + step, "t.toml"),
                    Contains("t.toml:4: key 'campaign.mains_Hz': must be 50 or 60"));
  CHECK_THROWS_WITH(
      parse_scenario(head + sensors + "[campaign.thresholds.rm3100]\nmodel = \"joint\"\n" + step, "t.toml"),
      Contains("t.toml:6: key 'campaign.thresholds.rm3100.model': \"joint\" fits the cage and the sensors"));
  CHECK_THROWS_AS(
      parse_scenario(head + sensors + "[campaign.thresholds.rm3100]\nmodel = \"joint\"\n" + step, "t.toml"),
      hh::InputError);
  // passes = 4: the sweep meets every region of the sphere in each quarter of its set points.
  const Scenario s = parse_scenario(head + sensors +
                                        "[[step]]\nkind = \"sphere_sweep\"\ndirections = 200\nmagnitude_uT = 50\n"
                                        "passes = 4\nholdout = 0\n",
                                    "t.toml");
  REQUIRE(s.setpoints.size() == 200);
  for (int q = 0; q < 4; ++q) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    int upper = 0;
    for (int k = 50 * q; k < 50 * (q + 1); ++k) {
      mean += s.setpoints[std::size_t(k)].field_uT / 50;
      upper += s.setpoints[std::size_t(k)].field_uT.z() > 0;
    }
    INFO("quarter " << q);
    CHECK(mean.norm() < 10);  // spread over the sphere, not a cap (a cap's mean is ~ 0.75·50 µT)
    CHECK(upper > 15);
    CHECK(upper < 35);
  }
}

TEST_CASE("a misspelt top-level table or key is refused at its line, not ignored", "[scenarios][hostile]") {
  // Issue 24: [[Step]], [[steps]] and bogus_top = 1 were ignored (exit 0), their set points silently missing.
  const std::string campaign = "[campaign]\nname = \"t\"\nsample_rate_Hz = 20\n[campaign.sensors.rm3100]\n";
  const std::string step = "[[step]]\nkind = \"null\"\n";
  struct Case {
    std::string text, message;
  };
  const std::vector<Case> cases = {
      {campaign + step + "[[Step]]\nkind = \"null\"\n",
       "t.toml:7: unknown top-level key 'Step': a scenario has a [campaign] table and [[step]] tables only (did you "
       "mean [[step]]?)"},
      {campaign + step + "\n[[steps]]\nkind = \"sphere_sweep\"\ndirections = 20\nmagnitude_uT = 40\n",
       "t.toml:8: unknown top-level key 'steps'"},
      {"bogus_top = 1\n" + campaign + step, "t.toml:1: unknown top-level key 'bogus_top'"},
  };
  for (const auto& c : cases) {
    INFO(c.message);
    CHECK_THROWS_WITH(parse_scenario(c.text, "t.toml"), Contains(c.message));
    CHECK_THROWS_AS(parse_scenario(c.text, "t.toml"), hh::InputError);
  }
}

TEST_CASE("a plan of millions of set points is refused from its count, before it is built", "[scenarios][hostile]") {
  // Issue 24: an orbit replay of ten million points was propagated and planned (72 s, 4.8 GB) before the 30-day
  // check refused it. Each step is now counted first, at its own line.
  const std::string campaign = "[campaign]\nname = \"t\"\nsample_rate_Hz = 20\n[campaign.sensors.rm3100]\n";
  const std::string orbit =
      "[step.orbit]\naltitude_km = 500\ninclination_deg = 97.4\nepoch = "
      "\"2025-08-01T00:00:00Z\"\nattitude = \"nadir\"\n";
  struct Case {
    std::string text, message;
  };
  const std::vector<Case> cases = {
      {campaign + "[[step]]\nkind = \"orbit_replay\"\nduration_s = 9999999\nstep_s = 1\nplayback_step_s = 0.3\n" +
           orbit,
       "t.toml:7: key 'step[0].duration_s': this step's 1e+07 set points take the campaign to 1e+07, more than "
       "1e+06"},
      // 4e5 points of 10 s: 46 days.
      {campaign + "[[step]]\nkind = \"orbit_replay\"\nduration_s = 399999\nstep_s = 1\nplayback_step_s = 10\n" +
           orbit,
       "t.toml:7: key 'step[0].duration_s': the campaign's settle and dwell add up to 46.3 days with this step's "
       "400000 set points, more than 30 days"},
      // Twelve directions of 1.46 days, then twelve more: the second step is refused at its own line.
      {campaign +
           "[[step]]\nkind = \"sphere_sweep\"\ndirections = 12\nmagnitude_uT = 40\nsettle_s = 86400\ndwell_s = "
           "40000\n[[step]]\nkind = \"sphere_sweep\"\ndirections = 12\nmagnitude_uT = 40\nsettle_s = 86400\n"
           "dwell_s = 40000\n",
       "t.toml:13: key 'step[1].directions': the campaign's settle and dwell add up to 35.1 days with this step's 12 "
       "set points"},
  };
  for (const auto& c : cases) {
    INFO(c.message);
    const auto t0 = std::chrono::steady_clock::now();
    CHECK_THROWS_WITH(parse_scenario(c.text, "t.toml"), Contains(c.message));
    // Counted, not built: the refusal takes well under a second (the orbit was 72 s before).
    CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 5.0);
  }
}
