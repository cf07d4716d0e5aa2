// SPDX-License-Identifier: MIT
// `harness compare` and `harness runs` as a user runs them, on simulated smoke runs: one chip in one cage twice
// (the ideal profile with [cage] truth_seed: exit 0, unchanged), the chip after a simulated vibration test
// ([rm3100.shift] scale_ppm: exit 5, the shifted parameter named largest, the simulator's truth changed by the
// shift), the JSON keys of the contract, the HTML report, bad inputs (exit 2 naming the path or key), and the
// listing's order, fields and CSV.
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "common/file_text.hpp"
#include "run_process.hpp"

using Catch::Matchers::Contains;
using hh::test::run_harness;
using hh::test::TempDir;
namespace fs = std::filesystem;

namespace {

std::string source(const std::string& rel) { return std::string(HARNESS_SOURCE_DIR) + "/" + rel; }

// The ideal profile with the cage's truth fixed, and `extra` before its [mmc5983] table.
std::string sim_config(const TempDir& dir, const std::string& name, const std::string& extra = "") {
  std::string text = hh::read_text_file(source("scenarios/sim/ideal.toml"), "profile");
  text.replace(text.find("[cage]\n"), 7, "[cage]\ntruth_seed = 7\n");
  text.insert(text.find("[mmc5983]\n"), extra);
  return dir.write(name, text);
}

std::string run(const TempDir& dir, const std::string& name, const std::string& config, int seed,
                const std::string& scenario = source("scenarios/smoke.toml")) {
  const std::string out = dir.path() + "/" + name;
  const auto r = run_harness(
      {"run", scenario, "--sim", "--sim-config", config, "--seed", std::to_string(seed), "--out", out, "--quiet"});
  INFO(r.err);
  REQUIRE((r.exit_code == 0 || r.exit_code == 5));
  return out;
}

// Three runs shared by the tests: A and B the same chip (seeds 1, 2), C the RM3100 after a 1000 ppm x-scale shift.
struct Programme {
  TempDir dir;
  std::string a, b, c;
  Programme() {
    const std::string same = sim_config(dir, "same.toml");
    const std::string shifted = sim_config(dir, "shifted.toml", "[rm3100.shift]\nscale_ppm = [1000, 0, 0]\n\n");
    a = run(dir, "a", same, 1);
    b = run(dir, "b", same, 2);
    c = run(dir, "c", shifted, 3);
  }
};

const Programme& programme() {
  static const Programme p;
  return p;
}

const nlohmann::json& parameter(const nlohmann::json& sensor, const std::string& name) {
  for (const auto& p : sensor.at("parameters"))
    if (p.at("name") == name) return p;
  FAIL("no parameter " << name);
  return sensor;
}

}  // namespace

TEST_CASE("harness compare: the same chip in the same cage twice is unchanged (exit 0)", "[calib][compare][cli]") {
  const auto& p = programme();
  const auto r = run_harness({"compare", p.a, p.b, "--json"});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j.at("same_cage") == true);
  for (const char* name : {"rm3100", "mmc5983"}) {
    INFO(name);
    const auto& s = j.at("sensors").at(name);
    for (const char* k : {"model", "verdict", "chi2", "dof", "chi2_p", "parameters"}) CHECK(s.contains(k));
    CHECK(s.at("model") == "vector");
    CHECK(s.at("verdict") == "unchanged");
    CHECK(s.at("dof") == 12);
    REQUIRE(s.at("parameters").size() == 12);
    for (const auto& q : s.at("parameters")) {
      for (const char* k : {"name", "a", "b", "difference", "sigma", "z"}) CHECK(q.contains(k));
      CHECK(q.at("difference").get<double>() ==
            Approx(q.at("b").get<double>() - q.at("a").get<double>()).margin(1e-15));
      CHECK(q.at("z").get<double>() ==
            Approx(q.at("difference").get<double>() / q.at("sigma").get<double>()).margin(1e-12));
    }
    // The cage's coil-matrix line (3000 ppm here) cancels: the σ of a scale change is the noise's, < 300 ppm.
    CHECK(parameter(s, "Kc_xx").at("sigma").get<double>() < 3e-4);
  }
  const auto table = run_harness({"compare", p.a, p.b});
  CHECK(table.exit_code == 0);
  CHECK_THAT(table.out, Contains("unchanged") && Contains("Same cage file") && Contains("largest changes"));
}

TEST_CASE("harness compare: a shifted chip is changed (exit 5), the shifted parameter named largest",
          "[calib][compare][cli]") {
  const auto& p = programme();
  const TempDir out;
  const std::string html = out.path() + "/compare.html";
  const auto r = run_harness({"compare", p.a, p.c, "--json", "--html", html});
  INFO(r.err);
  REQUIRE(r.exit_code == 5);
  const auto j = nlohmann::json::parse(r.out);
  const auto& rm = j.at("sensors").at("rm3100");
  CHECK(rm.at("verdict") == "changed");
  CHECK(rm.at("chi2_p").get<double>() < 1e-6);
  CHECK(rm.at("largest")[0] == "Kc_xx");
  // Kc ≈ S⁻¹: a gain 1000 ppm higher gives Kc_xx 1000 ppm lower, within a few σ of the noise.
  const auto& kxx = parameter(rm, "Kc_xx");
  CHECK(-kxx.at("difference").get<double>() / kxx.at("a").get<double>() == Approx(1e-3).margin(2.5e-4));
  CHECK(j.at("sensors").at("mmc5983").at("verdict") == "unchanged");
  const std::string page = hh::read_text_file(html, "html");
  CHECK_THAT(page, Contains("Changed beyond its uncertainty") && Contains("Kc_xx") && Contains("<table>"));
  // A looser threshold still fails it; the table names it.
  const auto table = run_harness({"compare", p.a, p.c, "--fail-p", "1e-9"});
  CHECK(table.exit_code == 5);
  CHECK_THAT(table.out, Contains("CHANGED beyond its uncertainty"));
}

TEST_CASE("simulation: [rm3100.shift] changes the chip the truth records by the shift", "[calib][compare][cli]") {
  const auto& p = programme();
  auto truth = [](const std::string& dir) {
    const auto j = nlohmann::json::parse(hh::read_text_file(dir + "/results.json", "results"));
    return j.at("sensors").at("rm3100").at("sim_truth");
  };
  const auto ta = truth(p.a), tc = truth(p.c), tb = truth(p.b);
  for (int c = 0; c < 3; ++c) {
    const double a = ta.at("chip").at("K")[0][c].get<double>();
    CHECK(tc.at("chip").at("K")[0][c].get<double>() == Approx(a * 1.001).epsilon(1e-12));
    CHECK(tb.at("chip").at("K")[0][c].get<double>() == Approx(a).epsilon(1e-12));  // the same chip
    CHECK(tc.at("chip").at("K")[1][c].get<double>() == Approx(ta.at("chip").at("K")[1][c].get<double>()));
  }
}

TEST_CASE("harness compare: bad inputs exit 2 naming the path or key", "[calib][compare][cli]") {
  const auto& p = programme();
  const TempDir dir;
  auto refused = [](const std::vector<std::string>& args, const std::string& says) {
    const auto r = run_harness(args);
    INFO(r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Contains(says));
  };
  refused({"compare", p.a, dir.path() + "/nowhere"}, "nowhere");
  fs::create_directories(dir.path() + "/empty");
  refused({"compare", p.a, dir.path() + "/empty"}, "empty/results.json");
  refused({"compare", p.a, p.b, "--model", "joint"}, "no model 'joint'");
  refused({"compare", p.a, p.b, "--fail-p", "0"}, "--fail-p");
  // A run of the RM3100 alone against one of the MMC5983MA alone: no sensor in both.
  auto one_sensor = [&](const std::string& sensor) {
    return dir.write(sensor + ".toml", "[campaign]\nname = \"one\"\ncage = \"" + source("cage/examples/sim.toml") +
                                           "\"\nsample_rate_Hz = 10\nholdout = 0.25\n[campaign.defaults]\n"
                                           "settle_s = 0.5\ndwell_s = 0.5\n[campaign.sensors." +
                                           sensor +
                                           "]\n[[step]]\nkind = \"sphere_sweep\"\ndirections = 32\n"
                                           "magnitude_uT = 45\n");
  };
  const std::string rm_only = one_sensor("rm3100");
  const std::string mmc_only = one_sensor("mmc5983");
  const std::string config = sim_config(dir, "same.toml");
  const auto r1 =
      run_harness({"run", rm_only, "--sim", "--sim-config", config, "--out", dir.path() + "/rm", "--quiet"});
  const auto r2 =
      run_harness({"run", mmc_only, "--sim", "--sim-config", config, "--out", dir.path() + "/mmc", "--quiet"});
  INFO(r1.err << r2.err);
  REQUIRE(fs::exists(dir.path() + "/rm/results.json"));
  REQUIRE(fs::exists(dir.path() + "/mmc/results.json"));
  refused({"compare", dir.path() + "/rm", dir.path() + "/mmc"}, "no sensor in both");
}

TEST_CASE("harness runs: every run under a directory, newest first, as a table, JSON and CSV", "[calib][runs][cli]") {
  const auto& p = programme();
  const auto r = run_harness({"runs", p.dir.path(), "--json"});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto runs = nlohmann::json::parse(r.out).at("runs");
  REQUIRE(runs.size() == 3);
  for (std::size_t k = 0; k + 1 < runs.size(); ++k)
    CHECK(runs[k].at("started_utc").get<std::string>() >= runs[k + 1].at("started_utc").get<std::string>());
  for (const auto& run : runs) {
    for (const char* k : {"dir", "scenario", "started_utc", "status", "verdict", "sensors"}) CHECK(run.contains(k));
    CHECK(run.at("scenario") == "smoke");
    for (const char* s : {"rm3100", "mmc5983"}) {
      const auto& sensor = run.at("sensors").at(s);
      CHECK(sensor.at("Kc_diagonal").size() == 3);
      CHECK(sensor.at("bc_uT").size() == 3);
      CHECK(sensor.at("vector_U95_uT").get<double>() > 0);
    }
  }
  const auto csv = run_harness({"runs", p.dir.path(), "--csv"});
  REQUIRE(csv.exit_code == 0);
  std::istringstream lines(csv.out);
  std::string header;
  std::getline(lines, header);
  CHECK(header.rfind("dir,scenario,started_utc,status,verdict,mode,sensor,", 0) == 0);
  int rows = 0;
  for (std::string line; std::getline(lines, line);) ++rows;
  CHECK(rows == 6);
  const auto table = run_harness({"runs", p.dir.path()});
  CHECK(table.exit_code == 0);
  CHECK_THAT(table.out, Contains("started_utc") && Contains("rm3100") && Contains("smoke"));
  const auto bad = run_harness({"runs", p.dir.path() + "/nowhere"});
  CHECK(bad.exit_code == 2);
  CHECK_THAT(bad.err, Contains("nowhere"));
}

TEST_CASE("harness compare --model known_magnitude: the symmetric gauge's six Kc entries and bc",
          "[calib][compare][cli]") {
  const auto& p = programme();
  const auto r = run_harness({"compare", p.a, p.c, "--model", "known_magnitude", "--json"});
  INFO(r.err);
  REQUIRE(r.exit_code == 5);
  const auto j = nlohmann::json::parse(r.out);
  const auto& rm = j.at("sensors").at("rm3100");
  CHECK(rm.at("symmetric_gauge") == true);
  CHECK(rm.at("dof") == 9);
  CHECK(rm.at("parameters").size() == 9);
  CHECK(rm.at("largest")[0] == "Kc_xx");
  CHECK(rm.at("verdict") == "changed");
  CHECK(j.at("sensors").at("mmc5983").at("verdict") == "unchanged");
}
