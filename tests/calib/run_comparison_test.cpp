// SPDX-License-Identifier: MIT
// calib_io's run comparison and run listing on results.json documents written here: the σ of each change from
// the two totals with the common cage lines counted once (same cage hash) or not, the χ² and verdict, the
// largest change named, the listing's order and fields, and bad inputs naming the path or key.
#include "calib_io/run_comparison.hpp"

#include <cmath>
#include <filesystem>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "calib_io/run_listing.hpp"
#include "common/errors.hpp"
#include "run_process.hpp"

using Catch::Matchers::Contains;
using hh::test::TempDir;
namespace fs = std::filesystem;

namespace {

nlohmann::json matrix(double diag, double off) { return {{diag, off, off}, {off, diag, off}, {off, off, diag}}; }

struct RunSpec {
  double Kc_xx = 1.01;
  double bc_x = 2.0;
  double noise_Kc = 4e-5, noise_bc = 0.002;  // the independent line's σ per parameter
  double cage_Kc = 3e-3, cage_bc = 0.07;     // the cage_coil_matrix line's
  std::string cage_sha256 = "c0ffee";
  std::string started = "2026-12-01T10:00:00Z";
  std::string verdict = "pass";
  bool line_sigmas = true;
};

// A results.json of one sensor "rm3100", model vector, with a two-line budget (noise, cage_coil_matrix).
std::string run_dir(const TempDir& tmp, const std::string& name, const RunSpec& s) {
  const fs::path dir = fs::path(tmp.path()) / name;
  fs::create_directories(dir);
  nlohmann::json Kc = matrix(1.0, 0.01);
  Kc[0][0] = s.Kc_xx;
  const double tKc = std::hypot(s.noise_Kc, s.cage_Kc), tbc = std::hypot(s.noise_bc, s.cage_bc);
  nlohmann::json vector = {{"Kc", Kc},
                           {"bc", {s.bc_x, -1.0, 0.5}},
                           {"sigma_Kc", matrix(s.noise_Kc, s.noise_Kc)},
                           {"sigma_bc", {s.noise_bc, s.noise_bc, s.noise_bc}},
                           {"sigma_total_Kc", matrix(tKc, tKc)},
                           {"sigma_total_bc", {tbc, tbc, tbc}}};
  auto line = [&](const char* source, double k, double b) {
    nlohmann::json l = {{"source", source}, {"offset_nT", {1, 1, 1}}, {"scale_ppm", {1, 1, 1}}, {"angle_arcsec", 1}};
    if (s.line_sigmas) {
      l["sigma_Kc"] = matrix(k, k);
      l["sigma_bc"] = {b, b, b};
    }
    return l;
  };
  nlohmann::json j = {{"schema", "helmholtz-harness-results/3"},
                      {"run",
                       {{"status", "complete"},
                        {"verdict", s.verdict},
                        {"scenario", "smoke"},
                        {"started_utc", s.started},
                        {"mode", "sim"},
                        {"cage_sha256", s.cage_sha256}}},
                      {"sensors",
                       {{"rm3100",
                         {{"verdict", s.verdict},
                          {"accuracy_claim_model", "vector"},
                          {"calibration", {{"vector", vector}, {"diagonal", {{"refused", "too few points"}}}}},
                          {"accuracy", {{"vector", {{"vector_U95_uT", 0.12}}}}},
                          {"budget",
                           {{"vector",
                             {line("noise", s.noise_Kc, s.noise_bc), line("cage_coil_matrix", s.cage_Kc, s.cage_bc),
                              line("total", tKc, tbc)}}}}}}}}};
  tmp.write(name + "/results.json", j.dump());
  return dir.string();
}

const hh::calib_io::ParameterChange& parameter(const hh::calib_io::SensorComparison& s, const std::string& name) {
  for (const auto& p : s.parameters)
    if (p.name == name) return p;
  FAIL("no parameter " << name);
  return s.parameters.front();
}

}  // namespace

TEST_CASE("compare: the same cage's coil-matrix line cancels in the difference; the rest adds",
          "[calib_io][compare]") {
  TempDir tmp;
  RunSpec a, b;
  b.Kc_xx = a.Kc_xx + 1e-5;
  const auto c = hh::calib_io::compare_runs(run_dir(tmp, "a", a), run_dir(tmp, "b", b), {});
  REQUIRE(c.same_cage);
  REQUIRE(c.sensors.size() == 1);
  const auto& s = c.sensors.front();
  CHECK(s.sensor == "rm3100");
  CHECK(s.dof == 12);
  CHECK(s.common_lines.size() == 2);
  // Only the two noise lines remain: √2 · 4e-5, not √2 · 3e-3.
  CHECK(parameter(s, "Kc_xx").sigma == Approx(std::sqrt(2.0) * 4e-5).epsilon(1e-9));
  CHECK(parameter(s, "bc_y").sigma == Approx(std::sqrt(2.0) * 0.002).epsilon(1e-9));
  CHECK(parameter(s, "Kc_xx").difference == Approx(1e-5));
  CHECK(parameter(s, "Kc_xx").z == Approx(1e-5 / (std::sqrt(2.0) * 4e-5)));
  CHECK_FALSE(s.changed);
  CHECK(s.chi2_p > 0.5);
  CHECK(s.largest.front() == "Kc_xx");
}

TEST_CASE("compare: a change of many σ of the difference is 'changed' and named largest", "[calib_io][compare]") {
  TempDir tmp;
  RunSpec a, b;
  b.bc_x = a.bc_x + 0.05;  // 0.05 µT: 18 σ of the difference (√2 · 2 nT), far inside the cage line's 70 nT
  const auto c = hh::calib_io::compare_runs(run_dir(tmp, "a", a), run_dir(tmp, "b", b), {});
  const auto& s = c.sensors.front();
  CHECK(s.changed);
  CHECK(s.largest.front() == "bc_x");
  CHECK(parameter(s, "bc_x").z == Approx(0.05 / (std::sqrt(2.0) * 0.002)));
  CHECK(s.chi2 == Approx(std::pow(0.05 / (std::sqrt(2.0) * 0.002), 2)));
  CHECK(s.chi2_p < 1e-10);
  const auto j = hh::calib_io::comparison_json(c);
  CHECK(j.at("sensors").at("rm3100").at("verdict") == "changed");
  CHECK(hh::calib_io::comparison_html(c).find("Changed beyond its uncertainty") != std::string::npos);
}

TEST_CASE("compare: different cage files count each run's total whole", "[calib_io][compare]") {
  TempDir tmp;
  RunSpec a, b;
  b.cage_sha256 = "beef";
  b.bc_x = a.bc_x + 0.05;
  const auto c = hh::calib_io::compare_runs(run_dir(tmp, "a", a), run_dir(tmp, "b", b), {});
  CHECK_FALSE(c.same_cage);
  const auto& s = c.sensors.front();
  CHECK(s.common_lines.empty());
  CHECK(parameter(s, "bc_x").sigma == Approx(std::sqrt(2.0) * std::hypot(0.002, 0.07)));
  CHECK_FALSE(s.changed);  // 0.05 µT is within √2 · 70 nT
}

TEST_CASE("compare: the common part of unequal sensitivities remains as |σa − σb|", "[calib_io][compare]") {
  TempDir tmp;
  RunSpec a, b;
  b.cage_Kc = 2e-3;  // B's campaign is less sensitive to the same cage error than A's
  const auto c = hh::calib_io::compare_runs(run_dir(tmp, "a", a), run_dir(tmp, "b", b), {});
  const double expected = std::sqrt(2 * 4e-5 * 4e-5 + 1e-3 * 1e-3);
  CHECK(parameter(c.sensors.front(), "Kc_xx").sigma == Approx(expected).epsilon(1e-9));
}

TEST_CASE("compare: a results.json without the lines' σ counts its total whole", "[calib_io][compare]") {
  TempDir tmp;
  RunSpec a, b;
  b.line_sigmas = false;
  const auto c = hh::calib_io::compare_runs(run_dir(tmp, "a", a), run_dir(tmp, "b", b), {});
  CHECK(c.same_cage);
  CHECK(c.sensors.front().common_lines.empty());
  CHECK(parameter(c.sensors.front(), "Kc_xx").sigma == Approx(std::sqrt(2.0) * std::hypot(4e-5, 3e-3)));
}

TEST_CASE("compare: bad inputs name the path or key", "[calib_io][compare]") {
  TempDir tmp;
  const std::string a = run_dir(tmp, "a", {});
  using hh::calib_io::compare_runs;
  CHECK_THROWS_WITH(compare_runs(a, tmp.path() + "/missing", {}),
                    Contains("missing") && Contains("no such directory"));
  fs::create_directories(tmp.path() + "/empty");
  CHECK_THROWS_WITH(compare_runs(a, tmp.path() + "/empty", {}), Contains("empty/results.json"));
  hh::calib_io::CompareOptions o;
  o.model = "full";
  CHECK_THROWS_WITH(compare_runs(a, a, o), Contains("no model 'full'"));
  o.model = "diagonal";
  CHECK_THROWS_WITH(compare_runs(a, a, o), Contains("refused"));
  fs::create_directories(tmp.path() + "/other");
  fs::create_directories(tmp.path() + "/broken");
  tmp.write("other/results.json", R"({"run": {}, "sensors": {"mmc5983": {}}})");
  CHECK_THROWS_WITH(compare_runs(a, tmp.path() + "/other", {}), Contains("no sensor in both"));
  tmp.write("broken/results.json", "{\"sensors\": {\n\"rm3100\": [1,}");
  CHECK_THROWS_WITH(compare_runs(a, tmp.path() + "/broken", {}), Contains("broken/results.json:2"));
  o = {};
  o.fail_p = 1.5;
  CHECK_THROWS_AS(compare_runs(a, a, o), hh::InputError);
}

TEST_CASE("runs: found under directories, newest first, with each sensor's key parameters", "[calib_io][runs]") {
  TempDir tmp;
  RunSpec old_run, new_run, mid;
  old_run.started = "2026-11-01T09:00:00Z";
  mid.started = "2026-11-15T09:00:00Z";
  new_run.started = "2026-12-20T09:00:00Z";
  new_run.verdict = "fail";
  (void)run_dir(tmp, "prog/qm/before", old_run);
  (void)run_dir(tmp, "prog/fm/after", new_run);
  (void)run_dir(tmp, "prog/qm/middle", mid);
  fs::create_directories(tmp.path() + "/prog/fm/killed");
  tmp.write("prog/fm/killed/run.sqlite", "");
  const auto runs = hh::calib_io::list_runs({tmp.path() + "/prog"});
  REQUIRE(runs.size() == 4);
  CHECK(runs[0].started_utc == new_run.started);
  CHECK(runs[0].verdict == "fail");
  CHECK(runs[1].started_utc == mid.started);
  CHECK(runs[2].started_utc == old_run.started);
  CHECK_FALSE(runs[3].reported);
  CHECK(runs[3].status == "unreported");
  const auto& s = runs[0].sensors.at(0);
  CHECK(s.name == "rm3100");
  CHECK(s.model == "vector");
  REQUIRE(s.Kc_diagonal);
  CHECK((*s.Kc_diagonal)(0) == Approx(1.01));
  CHECK(s.vector_U95_uT == Approx(0.12));
  const auto rows = hh::calib_io::runs_records(runs);
  REQUIRE(rows.size() == 4);
  for (const char* k : hh::calib_io::kRunsColumns) CHECK(rows[0].contains(k));
  CHECK(rows[0].at("bc_x_uT") == Approx(2.0));
  CHECK(rows[3].at("Kc_xx").is_null());
  const auto j = hh::calib_io::runs_json(runs);
  CHECK(j.at("runs")[0].at("sensors").at("rm3100").at("verdict") == "fail");
  CHECK_THROWS_WITH(hh::calib_io::list_runs({tmp.path() + "/nowhere"}), Contains("nowhere"));
}
