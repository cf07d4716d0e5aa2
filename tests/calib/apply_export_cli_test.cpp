// SPDX-License-Identifier: MIT
// `harness apply` and `harness calibration export`: a calibration applied to new samples, and the C header a
// flight computer includes, compiled here by the system C compiler and run on the same samples.
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <tuple>

#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "common/ordered_draws.hpp"
#include "csv_rows.hpp"
#include "run_process.hpp"
#include "synthetic.hpp"

using namespace hh::calib::test;
using Catch::Matchers::Contains;
using hh::test::run_harness;
using hh::test::run_process;
using hh::test::TempDir;

namespace {

std::string raw_csv(const hh::calib::Samples& raw, const std::vector<double>& T = {}) {
  std::string s = T.empty() ? "x,y,z\n" : "x,y,z,T\n";
  for (Eigen::Index i = 0; i < raw.cols(); ++i) {
    s += fmt::format("{:.17g},{:.17g},{:.17g}", raw(0, i), raw(1, i), raw(2, i));
    s += T.empty() ? "\n" : fmt::format(",{:.17g}\n", T[static_cast<std::size_t>(i)]);
  }
  return s;
}

// Every value of `a` within rel·|row of b| of `b` (the first three columns: a calibrated vector).
void check_agree(const std::vector<std::vector<double>>& a, const std::vector<std::vector<double>>& b,
                 std::size_t offset_a, double rel) {
  REQUIRE(a.size() == b.size());
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double scale = std::sqrt(b[i][0] * b[i][0] + b[i][1] * b[i][1] + b[i][2] * b[i][2]);
    for (std::size_t k = 0; k < 3; ++k) worst = std::max(worst, std::abs(a[i][offset_a + k] - b[i][k]) / scale);
  }
  INFO("worst relative difference " << worst);
  CHECK(worst <= rel);
}

// A C program around the header: reads "x,y,z[,T]" lines, prints the double and the float result.
std::string c_program(bool temperature) {
  return fmt::format(R"(#include <stdio.h>
#include "cal.h"
int main(void) {{
  double r[3], h[3], T = 0;
  float rf[3], hf[3];
  int i;
  while (scanf("%lf,%lf,%lf{0}", &r[0], &r[1], &r[2]{1}) == {2}) {{
    for (i = 0; i < 3; ++i) rf[i] = (float)r[i];
    cal_apply(r, {3}h);
    cal_apply_f(rf, {4}hf);
    printf("%.17g,%.17g,%.17g,%.9g,%.9g,%.9g\n", h[0], h[1], h[2], hf[0], hf[1], hf[2]);
  }}
  (void)T;
  return 0;
}}
)",
                     temperature ? ",%lf" : "", temperature ? ", &T" : "", temperature ? 4 : 3,
                     temperature ? "T, " : "", temperature ? "(float)T, " : "");
}

// Exports the calibration as a header, compiles it with the system C compiler (C99, warnings as errors) and
// checks its output against harness apply's: 1e-12 relative in double, 1e-6 in float.
void check_header(const TempDir& dir, const std::string& calibration, const std::string& samples, bool temperature) {
  const auto header = run_harness(
      {"calibration", "export", calibration, "--format", "c", "--name", "cal", "--out", dir.path() + "/cal.h"});
  REQUIRE(header.exit_code == 0);
  const std::string program = dir.write("main.c", c_program(temperature));
  const auto cc = run_process({"/usr/bin/cc", "-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror", "-O2", "-o",
                               dir.path() + "/apply_c", program});
  INFO(cc.err);
  REQUIRE(cc.exit_code == 0);
  std::string data_rows = samples.substr(samples.find('\n') + 1);
  const auto c = run_process({dir.path() + "/apply_c"}, data_rows);
  REQUIRE(c.exit_code == 0);
  std::vector<std::string> args = {"apply", calibration, "-"};
  if (temperature) args.insert(args.end(), {"--temperature-column", "T"});
  const auto apply = run_harness(args, samples);
  REQUIRE(apply.exit_code == 0);
  const auto c_rows = hh::test::csv_rows(c.out, false), apply_rows = hh::test::csv_rows(apply.out);
  check_agree(c_rows, apply_rows, 0, 1e-12);
  check_agree(c_rows, apply_rows, 3, 1e-6);
}

}  // namespace

TEST_CASE("apply writes Kc·raw + bc and |B|, with the propagated σ on request", "[calib][cli]") {
  TempDir dir;
  const Truth t = cross_coupled_truth();
  const auto cal = run_harness({"calibrate", "-", "--json", "--model", "full"},
                               raw_csv(make_raw(uniform_directions(1000, 301), t, 302)));
  REQUIRE(cal.exit_code == 0);
  const std::string cal_file = dir.write("cal.json", cal.out);
  const auto j = nlohmann::json::parse(cal.out);
  const auto fresh = make_raw(uniform_directions(200, 303), t, 304);
  const auto r = run_harness({"apply", cal_file, "-", "--sigma"}, raw_csv(fresh));
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.rfind("x,y,z,magnitude,sigma_x,sigma_y,sigma_z,sigma_magnitude\n", 0) == 0);
  const auto rows = hh::test::csv_rows(r.out);
  REQUIRE(rows.size() == 200);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    Eigen::Vector3d h = Eigen::Vector3d::Zero();
    for (int a = 0; a < 3; ++a) {
      h[a] = j["bc"][static_cast<std::size_t>(a)].get<double>();
      for (int b = 0; b < 3; ++b)
        h[a] += j["Kc"][static_cast<std::size_t>(a)][static_cast<std::size_t>(b)].get<double>() *
                fresh(b, static_cast<Eigen::Index>(i));
    }
    CHECK((Eigen::Vector3d(rows[i][0], rows[i][1], rows[i][2]) - h).norm() < 1e-12 * h.norm());
    CHECK(rows[i][3] == Approx(h.norm()).epsilon(1e-14));
    CHECK(rows[i][3] == Approx(j["H0"].get<double>()).epsilon(0.01));
    CHECK(rows[i][4] > 0);
    CHECK(rows[i][7] > 0);
  }
  const auto to_file = run_harness({"apply", cal_file, "-", "--out", dir.path() + "/h.csv"}, raw_csv(fresh));
  REQUIRE(to_file.exit_code == 0);
  CHECK(to_file.out.empty());
  std::ifstream written(dir.path() + "/h.csv");
  CHECK(std::string(std::istreambuf_iterator<char>(written), {}).rfind("x,y,z,magnitude\n", 0) == 0);
}

TEST_CASE("the exported C header gives harness apply's numbers (double 1e-12, float 1e-6)", "[calib][cli]") {
  TempDir dir;
  const Truth t = hu2019_slide_truth();
  const auto cal = run_harness({"calibrate", "-", "--json", "--model", "auto"},
                               raw_csv(make_raw(uniform_directions(800, 311), t, 312)));
  REQUIRE(cal.exit_code == 0);
  const std::string cal_file = dir.write("cal.json", cal.out);
  check_header(dir, cal_file, raw_csv(make_raw(uniform_directions(300, 313), t, 314)), false);
  const auto header = run_harness({"calibration", "export", cal_file, "--format", "c", "--name", "rm3100"});
  CHECK_THAT(header.out, Contains("static inline void rm3100_apply(") && Contains("rm3100_apply_f(") &&
                             Contains("µT") && Contains("SHA-256") && Contains("git revision") &&
                             Contains("model:") && Contains("1σ"));
  CHECK(run_harness({"calibration", "export", cal_file, "--format", "c", "--name", "9lives"}).exit_code == 2);
}

TEST_CASE("temperature terms travel through apply, the JSON export and the C header", "[calib][cli]") {
  TempDir dir;
  const Truth t = cross_coupled_truth();
  const int n = 1500;
  const auto dirs = uniform_directions(n, 321);
  std::string csv = "x,y,z,bx,by,bz,T\n";
  std::mt19937_64 rng(322);
  std::normal_distribution<double> g(0.0, 0.05);
  std::vector<double> T;
  hh::calib::Samples raw(3, n);
  for (int i = 0; i < n; ++i) {
    T.push_back(10.0 + 0.02 * i);
    const Eigen::Vector3d B = 45.0 * dirs.col(i);
    raw.col(i) = (1.0 + 40e-6 * (T.back() - 25.0)) * (t.K * B) + t.b +
                 Eigen::Vector3d(0.01, -0.02, 0.005) * (T.back() - 25.0) + hh::draw_vector3([&] { return g(rng); });
    csv += fmt::format("{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{:.6f}\n", raw(0, i), raw(1, i), raw(2, i),
                       B.x(), B.y(), B.z(), T.back());
  }
  const auto cal = run_harness({"calibrate", "-", "--json", "--model", "vector", "--reference-columns", "bx,by,bz",
                                "--temperature-column", "T"},
                               csv);
  REQUIRE(cal.exit_code == 0);
  const std::string cal_file = dir.write("cal.json", cal.out);
  CHECK(run_harness({"apply", cal_file, "-"}, raw_csv(raw, T)).exit_code == 2);  // no --temperature-column
  check_header(dir, cal_file, raw_csv(raw, T), true);

  // The JSON export is itself a calibration apply reads, with the same numbers.
  const auto exported = run_harness({"calibration", "export", cal_file, "--format", "json"});
  REQUIRE(exported.exit_code == 0);
  const auto e = nlohmann::json::parse(exported.out);
  CHECK(e["schema"] == "helmholtz-harness-calibration");
  CHECK(e["schema_version"] == 1);
  CHECK(e["temperature"]["reference_C"] == nlohmann::json::parse(cal.out)["reference_temperature_C"]);
  const std::string e_file = dir.write("export.json", exported.out);
  CHECK(run_harness({"apply", e_file, "-", "--temperature-column", "T"}, raw_csv(raw, T)).out ==
        run_harness({"apply", cal_file, "-", "--temperature-column", "T"}, raw_csv(raw, T)).out);
  const auto csv_export = run_harness({"calibration", "export", cal_file, "--format", "csv"});
  REQUIRE(csv_export.exit_code == 0);
  CHECK(csv_export.out.rfind("quantity,row,column,value,sigma,unit\n", 0) == 0);
  CHECK_THAT(csv_export.out, Contains("Kc_per_C,1,1,") && Contains("T0,,,"));
}

TEST_CASE("apply and export read one sensor's model from a campaign's results.json", "[calib][cli]") {
  TempDir dir;
  const nlohmann::json vector_cal = {{"Kc", {{1.01, 0.0, 0.0}, {0.0, 0.99, 0.0}, {0.0, 0.0, 1.0}}},
                                     {"bc", {1.0, -2.0, 0.5}},
                                     {"sigma_Kc", {{1e-4, 1e-4, 1e-4}, {1e-4, 1e-4, 1e-4}, {1e-4, 1e-4, 1e-4}}},
                                     {"sigma_bc", {0.01, 0.01, 0.01}}};
  nlohmann::json results = {{"run", {{"software_version", "0.1.0"}, {"git_revision", "abc"}}}};
  results["sensors"]["rm3100"]["calibration"]["vector"] = vector_cal;
  results["sensors"]["rm3100"]["calibration"]["full"] = {{"refused", "the samples are planar"}};
  results["sensors"]["mmc5983ma"]["calibration"]["vector"] = vector_cal;
  const std::string file = dir.write("results.json", results.dump());
  const std::string samples = "x,y,z\n10,20,30\n";
  const auto r = run_harness({"apply", file, "-", "--sensor", "rm3100"}, samples);
  REQUIRE(r.exit_code == 0);
  const auto rows = hh::test::csv_rows(r.out);
  CHECK(rows[0][0] == Approx(1.01 * 10 + 1.0));
  CHECK(rows[0][1] == Approx(0.99 * 20 - 2.0));
  const auto several = run_harness({"apply", file, "-"}, samples);
  CHECK(several.exit_code == 2);
  CHECK_THAT(several.err, Contains("--sensor"));
  const auto refused = run_harness({"apply", file, "-", "--sensor", "rm3100", "--model", "full"}, samples);
  CHECK(refused.exit_code == 2);
  CHECK_THAT(refused.err, Contains("planar"));
  CHECK(run_harness({"apply", file, "-", "--sensor", "nosuch"}, samples).exit_code == 2);
  const auto header = run_harness({"calibration", "export", file, "--sensor", "mmc5983ma", "--format", "c"});
  REQUIRE(header.exit_code == 0);
  CHECK_THAT(header.out, Contains("sensors.mmc5983ma.calibration.vector") && Contains("magnetometer_apply("));
  CHECK(run_harness({"apply", dir.write("bad.json", "{\"Kc\": [1, 2]}"), "-"}, samples).exit_code == 2);
  CHECK(run_harness({"apply", dir.path() + "/none.json", "-"}, samples).exit_code == 2);
}

TEST_CASE("calibrate and apply read one sensor's rows of harness export's samples.csv", "[calib][cli]") {
  TempDir dir;
  // Two sensors at the same commanded fields, as a campaign exports them: each its own calibration.
  const Truth t = cross_coupled_truth();
  const hh::calib::Samples d = uniform_directions(120, 31);
  std::string csv =
      "setpoint,sensor,t_s,raw_x,raw_y,raw_z,x_uT,y_uT,z_uT,flags,role,commanded_x_uT,commanded_y_uT,"
      "commanded_z_uT\n";
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 0.02);
  for (Eigen::Index i = 0; i < d.cols(); ++i) {
    const Eigen::Vector3d B = 40.0 * d.col(i);
    const Eigen::Vector3d a = t.K * B + t.b + hh::draw_vector3([&] { return g(rng); });
    const Eigen::Vector3d m = 1.05 * B + Eigen::Vector3d(8, -3, 2) + hh::draw_vector3([&] { return g(rng); });
    // Every tenth rm3100 sample saturated, as a driver flags it: its value a rail.
    const bool rail = i % 10 == 3;
    for (const auto& [name, raw, flags] :
         {std::tuple{"rm3100", rail ? Eigen::Vector3d(800, 800, 800) : a, rail}, std::tuple{"mmc5983", m, false}})
      csv += fmt::format("{},{},{},0,0,0,{:.9g},{:.9g},{:.9g},{},fit,{:.9g},{:.9g},{:.9g}\n", i, name,
                         0.1 * static_cast<double>(i), raw.x(), raw.y(), raw.z(), flags ? 1 : 0, B.x(), B.y(), B.z());
  }
  const std::string samples = dir.write("samples.csv", csv);
  const std::vector<std::string> vector = {"--model", "vector", "--reference-columns",
                                           "commanded_x_uT,commanded_y_uT,commanded_z_uT"};
  auto calibrate = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = {"calibrate", samples, "--json"};
    args.insert(args.end(), vector.begin(), vector.end());
    args.insert(args.end(), extra.begin(), extra.end());
    return run_harness(args);
  };
  const auto mixed = calibrate({});
  CHECK(mixed.exit_code == 2);
  CHECK_THAT(mixed.err, Contains("column 'sensor'") && Contains("2 sensors") && Contains("--sensor NAME"));

  const auto rm = calibrate({"--sensor", "rm3100"});
  INFO(rm.err);
  REQUIRE(rm.exit_code == 0);
  const auto j = nlohmann::json::parse(rm.out);
  CHECK(j["input"]["sensor"] == "rm3100");
  CHECK(j["input"]["rows_left_out"]["other_sensors"] == 120);
  CHECK(j["input"]["rows_left_out"]["flagged"] == 12);
  CHECK(j["n_samples"] == 108);
  // The saturated rails left out, the fit is the rm3100's own: Kc·K = I within a few σ.
  const Eigen::Matrix3d Kc = [&] {
    Eigen::Matrix3d m;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m(r, c) = j["Kc"][r][c].get<double>();
    return m;
  }();
  CHECK((Kc * t.K - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 2e-3);
  const auto summary = run_harness({"calibrate", samples, "--sensor", "mmc5983", "--model", "vector",
                                    "--reference-columns", "commanded_x_uT,commanded_y_uT,commanded_z_uT"});
  REQUIRE(summary.exit_code == 0);
  CHECK_THAT(summary.out, Contains("(sensor mmc5983; 120 rows of other sensors left out)"));
  CHECK(calibrate({"--sensor", "rm"}).exit_code == 2);

  // apply: the calibration's sensor chooses its rows, every one of them calibrated (flagged ones too).
  const std::string cal = dir.write("rm3100.json", rm.out);
  const auto applied = run_harness({"apply", cal, samples, "--sensor", "rm3100"});
  INFO(applied.err);
  REQUIRE(applied.exit_code == 0);
  CHECK(hh::test::csv_rows(applied.out).size() == 120);
  CHECK(run_harness({"apply", cal, samples}).exit_code == 2);  // whose rows?
  CHECK(run_harness({"apply", cal, samples, "--sensor", "rm3100", "--model", "vector"}).exit_code == 2);
}
