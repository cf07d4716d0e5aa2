// SPDX-License-Identifier: MIT
// `harness plan` as a user runs it: the JSON keys of issue 26, the table, bad input (exit 2 naming the file,
// line or key), and the plan against a Monte Carlo of its own scenario (seeded simulated campaigns of a
// noise-only cage: the predicted σ against the RMS error of the vector calibration against the simulator's
// truth).
#include <cmath>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "common/file_text.hpp"
#include "run_process.hpp"

using Catch::Matchers::Contains;
using hh::test::run_harness;
using hh::test::TempDir;

namespace {

std::string source(const std::string& rel) { return std::string(HARNESS_SOURCE_DIR) + "/" + rel; }

// Two sphere sweeps (the second at half the directions) and a check step, on the example cage.
std::string scenario(const std::string& cage, const std::string& steps_extra = "") {
  return "[campaign]\nname = \"plan\"\ncage = \"" + cage +
         "\"\nsample_rate_Hz = 10\nholdout = 0.25\n[campaign.defaults]\nsettle_s = 0.2\ndwell_s = 0.5\n"
         "[campaign.sensors.rm3100]\n[campaign.sensors.mmc5983]\n"
         "[[step]]\nkind = \"sphere_sweep\"\ndirections = 40\nmagnitude_uT = 45\n"
         "[[step]]\nkind = \"sphere_sweep\"\ndirections = 20\nmagnitude_uT = 45\n"
         "[[step]]\nkind = \"axis_sweeps\"\nmagnitude_uT = 40\n" +
         steps_extra;
}

// The example cage without its [uncertainty] table: for a simulated cage that has no error.
std::string unstated_cage(const TempDir& dir) {
  std::string text = hh::read_text_file(source("cage/examples/sim.toml"), "cage");
  const auto at = text.find("\n[uncertainty]");
  const auto next = text.find("\n[", at + 2);
  text.erase(at, next == std::string::npos ? std::string::npos : next - at);
  return dir.write("cage.toml", text);
}

}  // namespace

TEST_CASE("harness plan --json: duration, set points, predicted σ and U95 per sensor and model",
          "[runner][plan][cli]") {
  TempDir dir;
  const auto r = run_harness({"plan", dir.write("s.toml", scenario(source("cage/examples/sim.toml"))), "--json"});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j.at("setpoints") == 40 + 20 + 6);
  // Settle 0.2 s + dwell 0.5 s per set point.
  CHECK(j.at("duration_s").get<double>() == Approx(66 * 0.7));
  CHECK(j.at("fit_setpoints") == 30 + 15);
  for (const char* sensor : {"rm3100", "mmc5983"}) {
    const auto& s = j.at("sensors").at(sensor);
    const auto& v = s.at("calibration").at("vector");
    REQUIRE(v.at("predicted_sigma_Kc").size() == 3);
    CHECK(v.at("predicted_sigma_Kc")[0][0].get<double>() > 0);
    CHECK(v.at("predicted_sigma_bc").size() == 3);
    const auto& k = s.at("calibration").at("known_magnitude");
    CHECK(k.at("predicted_sigma_Kc_symmetric")[1][1].get<double>() > 0);
    CHECK(k.at("predicted_sigma_bc_symmetric")[2].get<double>() > 0);
    // The example cage states 0.3 µT of ambient: σ(bc) at least that.
    CHECK(v.at("predicted_sigma_bc")[0].get<double>() >= 0.3);
    CHECK(v.at("predicted_budget").at("cage_ambient").at("offset_nT")[0].get<double>() == Approx(300).epsilon(0.05));
    CHECK(s.at("accuracy").at("vector").at("vector_U95_uT").get<double>() > 2 * 0.3);
    CHECK(s.at("accuracy").at("known_magnitude").contains("vector_U95_uT"));
    const auto& lev = s.at("leverage");
    REQUIRE(lev.size() == 3);
    CHECK(lev[0].at("kind") == "sphere_sweep");
    CHECK(lev[0].at("fit_setpoints") == 30);
    CHECK(lev[0].at("sigma_ratio_without").at("vector").get<double>() >= 1);
    CHECK(lev[2].at("kind") == "axis_sweeps");
    CHECK(lev[2].at("sigma_ratio_without").at("vector") == 1);
  }
  CHECK(j.at("noise_source").get<std::string>().find("realistic") != std::string::npos);
}

TEST_CASE("harness plan prints a table with the leverage of each step", "[runner][plan][cli]") {
  TempDir dir;
  const auto r = run_harness(
      {"plan", dir.write("s.toml", scenario(source("cage/examples/sim.toml"))), "--sim-profile", "ideal"});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.out, Contains("66 set points (45 fit, 15 hold-out)"));
  CHECK_THAT(r.out, Contains("known_magnitude"));
  CHECK_THAT(r.out, Contains("leverage"));
  CHECK_THAT(r.out, Contains("no fit set points"));
  CHECK_THAT(r.out, Contains("simulation profile ideal"));
}

TEST_CASE("harness plan refuses bad input with exit 2, naming the file, line or key", "[runner][plan][cli]") {
  TempDir dir;
  const auto missing = run_harness({"plan", dir.path() + "/none.toml"});
  CHECK(missing.exit_code == 2);
  CHECK_THAT(missing.err, Contains("none.toml"));
  const std::string bad_key = dir.write(
      "k.toml", scenario(source("cage/examples/sim.toml"), "[[step]]\nkind = \"null\"\ncolour = \"red\"\n"));
  const auto key = run_harness({"plan", bad_key});
  CHECK(key.exit_code == 2);
  CHECK_THAT(key.err, Contains("k.toml:"));
  CHECK_THAT(key.err, Contains("colour"));
  // No fit set points: nothing to predict.
  const std::string none =
      dir.write("n.toml", "[campaign]\nname = \"n\"\ncage = \"" + source("cage/examples/sim.toml") +
                              "\"\nsample_rate_Hz = 10\n[campaign.sensors.rm3100]\n[[step]]\nkind = \"axis_sweeps\"\n"
                              "magnitude_uT = 40\n");
  const auto unfit = run_harness({"plan", none});
  CHECK(unfit.exit_code == 2);
  CHECK_THAT(unfit.err, Contains("fit set points"));
  // A field beyond the cage's limits, refused before any prediction as `harness run` refuses it.
  const std::string strong = dir.write(
      "f.toml",
      scenario(source("cage/examples/sim.toml"), "[[step]]\nkind = \"setpoints\"\nfields_uT = [[0, 0, 5000]]\n"));
  const auto limit = run_harness({"plan", strong});
  CHECK(limit.exit_code == 2);
  CHECK_THAT(limit.err, Contains("outside the cage's limits"));
  const auto profile = run_harness({"plan", bad_key, "--sim-profile", "gentle"});
  CHECK(profile.exit_code == 2);
  const auto both = run_harness({"plan", none, "--sim-profile", "ideal", "--sim-config", none});
  CHECK(both.exit_code == 2);
  const auto cage = run_harness({"plan", none, "--cage", dir.path() + "/no-cage.toml"});
  CHECK(cage.exit_code == 2);
  CHECK_THAT(cage.err, Contains("no-cage.toml"));
}

TEST_CASE("harness plan against a Monte Carlo of its own scenario: noise-only cage, vector model",
          "[runner][plan][cli][monte_carlo]") {
  // A perfect simulated cage and fixed chips: the σ is the chips' noise alone, the plan's Cramér–Rao bound.
  TempDir dir;
  const std::string sim =
      dir.write("sim.toml",
                "[cage]\ncoil_matrix_error_relative = 0\nambient_offset_uT = [0.0, 0.0, 0.0]\nambient_sigma_uT = 0\n"
                "ambient_drift_amplitude_uT = 0\nsupply_gain_error_relative = 0\nsupply_offset_error_A = 0\n"
                "supply_noise_A = 0\nsupply_ripple_A = 0\nreadback_noise_counts = 0\nmains_pickup_uT = 0\n"
                "[rm3100]\nhard_iron_uT = [3.2, -1.7, 2.4]\n[mmc5983]\nhard_iron_uT = [-2.6, 1.9, -0.8]\n"
                "temperature_drift_C_per_h = 0.0\n");
  const std::string cage = unstated_cage(dir);
  const std::string sc = dir.write("s.toml", scenario(cage));
  const auto p = run_harness({"plan", sc, "--sim-config", sim, "--json", "--no-leverage"});
  INFO(p.err);
  REQUIRE(p.exit_code == 0);
  const auto plan = nlohmann::json::parse(p.out);
  constexpr int kRuns = 12;
  double sum_z2 = 0;
  int count = 0;
  for (int seed = 1; seed <= kRuns; ++seed) {
    const std::string out = dir.path() + "/run" + std::to_string(seed);
    const auto r = run_harness(
        {"run", sc, "--sim", "--sim-config", sim, "--seed", std::to_string(seed), "--out", out, "--quiet"});
    INFO(r.err);
    REQUIRE((r.exit_code == 0 || r.exit_code == 5));
    const auto results = nlohmann::json::parse(hh::read_text_file(out + "/results.json", "results"));
    for (const char* sensor : {"rm3100", "mmc5983"}) {
      const auto& o = results.at("sensors").at(sensor);
      const auto& v = o.at("calibration").at("vector");
      const auto& t = o.at("sim_truth");
      const auto& pred = plan.at("sensors").at(sensor).at("calibration").at("vector");
      for (int a = 0; a < 3; ++a) {
        for (int c = 0; c < 3; ++c) {
          const double z = (v.at("Kc")[a][c].get<double>() - t.at("Kc")[a][c].get<double>()) /
                           pred.at("predicted_sigma_Kc")[a][c].get<double>();
          sum_z2 += z * z;
          ++count;
        }
        const double z = (v.at("bc")[a].get<double>() - t.at("bc")[a].get<double>()) /
                         pred.at("predicted_sigma_bc")[a].get<double>();
        sum_z2 += z * z;
        ++count;
      }
    }
  }
  // 288 errors over their predicted σ: an RMS of 1 within about ±4 % (1/√(2·288)) if the bound is the σ.
  const double rms = std::sqrt(sum_z2 / count);
  INFO("RMS of error / predicted sigma over " << count << ": " << rms);
  CHECK(rms > 0.85);
  CHECK(rms < 1.15);
}
