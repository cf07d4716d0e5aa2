// SPDX-License-Identifier: MIT
// `harness calibrate` with the column options: named raw columns, the export's x_uT columns, per-sample
// magnitudes, reference vectors (--model vector) and temperature terms.
#include <algorithm>
#include <regex>
#include <string>
#include <vector>

#include <Eigen/LU>
#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "calib/vector_fit.hpp"
#include "common/file_text.hpp"
#include "common/ordered_draws.hpp"
#include "run_process.hpp"
#include "synthetic.hpp"

using namespace hh::calib::test;
using Catch::Matchers::Contains;
using hh::test::run_harness;

namespace {

Eigen::Matrix3d matrix_of(const nlohmann::json& j) {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = j[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)].get<double>();
  return m;
}

Eigen::Vector3d vector_of(const nlohmann::json& j) {
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

// Samples in several constant fields, as a cage run or a scalar reference gives them.
struct CageData {
  hh::calib::Samples raw, field;
  Truth truth;
};

CageData cage_data(int n, std::uint64_t seed) {
  CageData d;
  d.truth = cross_coupled_truth();
  d.truth.K *= 1.05;  // a gain error only a known magnitude can see
  const hh::calib::Samples dirs = uniform_directions(n, seed);
  d.field.resize(3, n);
  for (int i = 0; i < n; ++i) d.field.col(i) = (20.0 + 20.0 * (i % 3)) * dirs.col(i);
  std::mt19937_64 rng(seed + 1);
  std::normal_distribution<double> g(0.0, d.truth.sigma);
  d.raw.resize(3, n);
  for (int i = 0; i < n; ++i)
    d.raw.col(i) = d.truth.K * d.field.col(i) + d.truth.b + hh::draw_vector3([&] { return g(rng); });
  return d;
}

std::string cage_csv(const CageData& d, const std::string& extra_header = "",
                     const std::function<std::string(int)>& extra = {}) {
  std::string s = "x_uT,y_uT,z_uT,bx,by,bz,B" + extra_header + "\n";
  for (Eigen::Index i = 0; i < d.raw.cols(); ++i)
    s += fmt::format("{:.9f},{:.9f},{:.9f},{:.9f},{:.9f},{:.9f},{:.9f}{}\n", d.raw(0, i), d.raw(1, i), d.raw(2, i),
                     d.field(0, i), d.field(1, i), d.field(2, i), d.field.col(i).norm(),
                     extra ? extra(static_cast<int>(i)) : "");
  return s;
}

}  // namespace

TEST_CASE("calibrate reads --columns and the x_uT columns of harness export", "[calib][cli]") {
  const auto raw = make_raw(uniform_directions(400, 201), cross_coupled_truth(), 202);
  std::string plain = "x,y,z\n", named = "mx,my,mz\n", exported = "setpoint,sensor,x_uT,y_uT,z_uT\n";
  for (Eigen::Index i = 0; i < raw.cols(); ++i) {
    const auto row = fmt::format("{:.9f},{:.9f},{:.9f}\n", raw(0, i), raw(1, i), raw(2, i));
    plain += row;
    named += row;
    exported += "0,rm3100," + row;
  }
  const auto a = run_harness({"calibrate", "-", "--json"}, plain);
  const auto b = run_harness({"calibrate", "-", "--json", "--columns", "mx,my,mz"}, named);
  const auto c = run_harness({"calibrate", "-", "--json"}, "\xEF\xBB\xBF" + exported);
  REQUIRE(a.exit_code == 0);
  REQUIRE(b.exit_code == 0);
  REQUIRE(c.exit_code == 0);
  CHECK(nlohmann::json::parse(a.out)["Kc"] == nlohmann::json::parse(b.out)["Kc"]);
  CHECK(nlohmann::json::parse(a.out)["Kc"] == nlohmann::json::parse(c.out)["Kc"]);
  CHECK(nlohmann::json::parse(c.out)["input"]["columns"] == nlohmann::json({"x_uT", "y_uT", "z_uT"}));
  const auto missing = run_harness({"calibrate", "-", "--columns", "mx,my,q"}, named);
  CHECK(missing.exit_code == 2);
  CHECK_THAT(missing.err, Contains("stdin:1: missing column 'q'"));
  CHECK(run_harness({"calibrate", "-", "--columns", "mx,my"}, named).exit_code == 2);
}

TEST_CASE("calibrate --magnitude-column recovers the absolute scale from per-sample magnitudes", "[calib][cli]") {
  const CageData d = cage_data(3000, 211);
  const std::string csv = cage_csv(d);
  const auto r = run_harness({"calibrate", "-", "--json", "--magnitude-column", "B"}, csv);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["per_sample_magnitude"] == true);
  CHECK(j["known_magnitude"] == true);
  const Eigen::Vector3d s = singular_values(matrix_of(j["Kc"]) * d.truth.K);
  CHECK((s.array() - 1.0).abs().maxCoeff() < 2e-3);
  CHECK(j["residual_rms_uT"].get<double>() < 2 * d.truth.sigma);
  // The robust fit with per-sample magnitudes, with spikes.
  CageData e = d;
  const auto bad = add_spikes(e.raw, 0.05, 20, 600, 212);
  const auto robust = run_harness({"calibrate", "-", "--json", "--magnitude-column", "B", "--robust"}, cage_csv(e));
  REQUIRE(robust.exit_code == 0);
  // Every spike that moves the calibrated magnitude by more than 1 µT (20 σ) is flagged, and few clean samples
  // are (a spike nearly tangent to the sphere of its field's magnitude leaves |B| as it was: a magnitude fit
  // cannot see it). The first form of this test counted flags against spikes: it held for GCC's draw of these
  // data but not for clang's (the order of g(rng), g(rng), g(rng) in a constructor's arguments is unspecified),
  // where one spike moves |B| by less than 1 µT and is not flagged (ASan build: 149 flags).
  const auto flagged = nlohmann::json::parse(robust.out)["outliers"].get<std::vector<std::size_t>>();
  const Eigen::Matrix3d K_inv = d.truth.K.inverse();
  std::size_t visible = 0, found = 0;
  for (const std::size_t i : bad) {
    const auto c = static_cast<Eigen::Index>(i);
    if (std::abs((K_inv * (e.raw.col(c) - d.truth.b)).norm() - d.field.col(c).norm()) < 1.0) continue;
    ++visible;
    if (std::find(flagged.begin(), flagged.end(), i) != flagged.end()) ++found;
  }
  INFO(visible << " of " << bad.size() << " spikes move |B| by 1 µT or more; " << found << " of them flagged, "
               << flagged.size() << " samples flagged in all");
  CHECK(visible >= bad.size() * 9 / 10);
  CHECK(found == visible);
  CHECK(flagged.size() <= bad.size() + 15);
  // A single magnitude cannot describe these data.
  const auto single = run_harness({"calibrate", "-", "--json", "--field-magnitude", "40"}, csv);
  REQUIRE(single.exit_code == 0);
  CHECK(nlohmann::json::parse(single.out)["residual_rms_uT"].get<double>() > 1.0);
  const auto both = run_harness({"calibrate", "-", "--field-magnitude", "40", "--magnitude-column", "B"}, csv);
  CHECK(both.exit_code == 2);
  const auto summary = run_harness({"calibrate", "-", "--magnitude-column", "B"}, csv);
  CHECK_THAT(summary.out, Contains("mean of the per-sample magnitudes"));
}

TEST_CASE("calibrate --model vector is the campaign's vector fit", "[calib][cli]") {
  const CageData d = cage_data(600, 221);
  const auto r =
      run_harness({"calibrate", "-", "--json", "--model", "vector", "--reference-columns", "bx,by,bz"}, cage_csv(d));
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["model"] == "vector");
  // The same library code as the campaign's analysis, to rounding of the CSV's 9 decimals.
  std::string csv = cage_csv(d);
  const hh::calib::VectorCalibration v = hh::calib::fit_vector(d.raw, d.field);
  CHECK((matrix_of(j["Kc"]) - v.Kc).cwiseAbs().maxCoeff() < 1e-7);
  CHECK((vector_of(j["bc"]) - v.bc).cwiseAbs().maxCoeff() < 1e-6);
  CHECK(j["mounting_rotation_angle_deg"].get<double>() == Approx(4.0).margin(0.05));
  CHECK((matrix_of(j["Kc"]) * d.truth.K - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-3);
  for (const char* key : {"sigma_Kc", "sigma_bc", "K", "b_uT", "mounting_rotation", "sigma_rotation_vector_deg",
                          "residual_rms_uT", "schema_version", "input"})
    CHECK(j.contains(key));
  const auto summary =
      run_harness({"calibrate", "-", "--model", "vector", "--reference-columns", "bx,by,bz"}, cage_csv(d));
  CHECK_THAT(summary.out, Contains("mounting rotation"));
  CHECK(run_harness({"calibrate", "-", "--model", "vector"}, csv).exit_code == 2);
  CHECK(run_harness({"calibrate", "-", "--reference-columns", "bx,by,bz"}, csv).exit_code == 2);
  CHECK(run_harness(
            {"calibrate", "-", "--model", "vector", "--reference-columns", "bx,by,bz", "--noise-sigma", "0.05"}, csv)
            .exit_code == 2);
}

TEST_CASE("calibrate --model vector --robust lists the outliers and fits the rest", "[calib][cli][robust]") {
  CageData d = cage_data(1500, 241);
  const hh::calib::VectorCalibration clean = hh::calib::fit_vector(d.raw, d.field);
  const auto bad = add_axis_spikes(d.raw, 0.2, 300.0, 242);
  const auto r = run_harness(
      {"calibrate", "-", "--json", "--model", "vector", "--reference-columns", "bx,by,bz", "--robust"}, cage_csv(d));
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  const auto outliers = j["outliers"].get<std::vector<std::size_t>>();
  CHECK(outliers == bad);  // 300 µT spikes on 50 µT: every one flagged, no good sample
  CHECK(j["n_used"] == 1500 - bad.size());
  CHECK((matrix_of(j["Kc"]) - clean.Kc).cwiseAbs().maxCoeff() < 5 * clean.sigma_Kc.maxCoeff());
  const auto plain =
      run_harness({"calibrate", "-", "--json", "--model", "vector", "--reference-columns", "bx,by,bz"}, cage_csv(d));
  REQUIRE(plain.exit_code == 0);
  CHECK(nlohmann::json::parse(plain.out)["outliers"].empty());
  CHECK(nlohmann::json::parse(plain.out)["residual_rms_uT"].get<double>() > 10 * j["residual_rms_uT"].get<double>());
  const auto summary = run_harness(
      {"calibrate", "-", "--model", "vector", "--reference-columns", "bx,by,bz", "--robust"}, cage_csv(d));
  CHECK_THAT(summary.out, Contains(fmt::format("outliers excluded: {}", bad.size())));
  // With temperature terms too.
  const auto t =
      run_harness({"calibrate", "-", "--json", "--model", "vector", "--reference-columns", "bx,by,bz",
                   "--temperature-column", "T", "--robust"},
                  cage_csv(d, ",T", [](int i) { return fmt::format(",{}", 20.0 + (i * 37 % 100) * 0.1); }));
  REQUIRE(t.exit_code == 0);
  CHECK(nlohmann::json::parse(t.out)["outliers"].get<std::vector<std::size_t>>() == bad);
}

TEST_CASE("calibrate --temperature-column fits offsets and scales linear in temperature", "[calib][cli]") {
  const CageData d = cage_data(2000, 231);
  // Truth: the calibration at T is Kc(T) = Kc0 + ΔT·G, bc(T) = bc0 + ΔT·g about T0 = 20 °C; raw from B.
  const Eigen::Matrix3d Kc0 = d.truth.K.inverse();
  const Eigen::Vector3d bc0 = -Kc0 * d.truth.b;
  const Eigen::Matrix3d G = Eigen::Vector3d(30e-6, -20e-6, 50e-6).asDiagonal();
  const Eigen::Vector3d g(0.004, -0.002, 0.003);
  std::vector<double> T(2000);
  CageData t = d;
  for (int i = 0; i < 2000; ++i) {
    T[static_cast<std::size_t>(i)] = 20.0 + 15.0 * std::sin(i * 0.01);
    const double dT = T[static_cast<std::size_t>(i)] - 20.0;
    const Eigen::Matrix3d Kc = Kc0 + dT * G;
    t.raw.col(i) =
        Kc.inverse() * (d.field.col(i) - bc0 - dT * g) + (d.raw.col(i) - d.truth.K * d.field.col(i) - d.truth.b);
  }
  const std::string csv =
      cage_csv(t, ",T", [&](int i) { return fmt::format(",{:.6f}", T[static_cast<std::size_t>(i)]); });
  const auto r = run_harness({"calibrate", "-", "--json", "--model", "vector", "--reference-columns", "bx,by,bz",
                              "--temperature-column", "T", "--reference-temperature", "20"},
                             csv);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["reference_temperature_C"] == 20.0);
  const Eigen::Matrix3d Kt = matrix_of(j["Kc_per_C"]), sKt = matrix_of(j["sigma_Kc_per_C"]);
  const Eigen::Vector3d bt = vector_of(j["bc_per_C"]), sbt = vector_of(j["sigma_bc_per_C"]);
  for (int a = 0; a < 3; ++a) {
    CHECK(std::abs(bt[a] - g[a]) < 4 * sbt[a]);
    for (int b = 0; b < 3; ++b) CHECK(std::abs(Kt(a, b) - G(a, b)) < 4 * sKt(a, b));
  }
  CHECK((matrix_of(j["Kc"]) - Kc0).cwiseAbs().maxCoeff() < 1e-3);
  const auto summary = run_harness(
      {"calibrate", "-", "--model", "vector", "--reference-columns", "bx,by,bz", "--temperature-column", "T"}, csv);
  CHECK_THAT(summary.out, Contains("Kc_per_C") && Contains("temperature spread"));

  // A constant temperature does not determine the terms: exit 3 with the reason.
  const std::string flat = cage_csv(d, ",T", [](int) { return std::string(",21.5"); });
  const auto refused = run_harness(
      {"calibrate", "-", "--model", "vector", "--reference-columns", "bx,by,bz", "--temperature-column", "T"}, flat);
  CHECK(refused.exit_code == 3);
  CHECK_THAT(refused.err, Contains("temperature spread"));
  CHECK(run_harness({"calibrate", "-", "--reference-temperature", "20"}, flat).exit_code == 2);
  CHECK(run_harness({"calibrate", "-", "--temperature-column", "T"}, flat).exit_code == 2);
}

TEST_CASE("calibrate --help shows every option with an example", "[calib][cli]") {
  const auto help = run_harness({"calibrate", "--help"});
  REQUIRE(help.exit_code == 0);
  const std::string docs = hh::read_text_file(std::string(HARNESS_SOURCE_DIR) + "/docs/calibrate.md");
  // The options as --help lists them (its one source), -h,--help and --version aside.
  std::vector<std::string> options;
  const std::size_t from = help.out.find("\nOptions:");
  REQUIRE(from != std::string::npos);
  const std::string listed = help.out.substr(from, help.out.find("\n\n", from + 1) - from);
  const std::regex option_line(R"(\n  (--[a-z][a-z0-9-]*))");
  for (auto it = std::sregex_iterator(listed.begin(), listed.end(), option_line); it != std::sregex_iterator(); ++it)
    if ((*it)[1] != "--version") options.push_back((*it)[1]);
  CHECK(options.size() >= 12);
  for (const std::string& option : options) {
    INFO(option);
    // Once in the option list and once in an example.
    const std::size_t first = help.out.find(option);
    REQUIRE(first != std::string::npos);
    CHECK(help.out.find(option, help.out.find("Examples:")) != std::string::npos);
    // And a row of docs/calibrate.md's option table whose example uses it.
    const std::size_t row = docs.find("\n| `" + std::string(option));
    REQUIRE(row != std::string::npos);
    const std::string line = docs.substr(row + 1, docs.find('\n', row + 1) - row - 1);
    const std::size_t example = line.find("`harness calibrate");
    REQUIRE(example != std::string::npos);
    CHECK(line.find(option, example) != std::string::npos);
  }
}

TEST_CASE("without --robust, gross outliers that wreck the fit are named and --robust is suggested",
          "[calib][cli][robust]") {
  // Issue 24: 2 % gross outliers got "rotate the sensor through more orientations" (or "not an ellipsoid"),
  // advice for another fault; the robust fit of the same file succeeds.
  auto csv_of = [](const hh::calib::Samples& raw) {
    std::string s = "x,y,z\n";
    for (Eigen::Index i = 0; i < raw.cols(); ++i) s += fmt::format("{},{},{}\n", raw(0, i), raw(1, i), raw(2, i));
    return s;
  };
  int refused = 0;
  for (const std::uint64_t seed : {301u, 302u, 303u}) {
    hh::calib::Samples raw = make_raw(uniform_directions(600, seed), hu2019_slide_truth(), seed + 10);
    const auto spiked = add_spikes(raw, 0.02, 1000, 3000, seed + 20);  // 12 samples, 1 to 3 mT off
    const std::string csv = csv_of(raw);
    const auto plain = run_harness({"calibrate", "-"}, csv);
    INFO("seed " << seed << ": " << plain.err);
    if (plain.exit_code == 0) continue;  // the fit survived them: nothing misleading said
    ++refused;
    CHECK(plain.exit_code == 3);
    CHECK_THAT(plain.err, Contains(fmt::format("{} of 600 samples (2.0 %) lie far from the calibration the other "
                                               "{} determine: gross outliers",
                                               spiked.size(), 600 - spiked.size())) &&
                              Contains("run again with --robust"));
    CHECK(run_harness({"calibrate", "-", "--robust"}, csv).exit_code == 0);
  }
  CHECK(refused >= 2);  // 1-3 mT spikes wreck the plain fit in these draws
  // A refusal that outliers do not explain keeps its own advice: samples on one circle.
  const hh::calib::Samples circle = make_raw(rotation_about_z(600, 10.0), hu2019_slide_truth(), 7);
  const auto flat = run_harness({"calibrate", "-"}, csv_of(circle));
  INFO(flat.err);
  CHECK(flat.exit_code == 3);
  CHECK_THAT(flat.err, !Contains("--robust"));
}
