// SPDX-License-Identifier: MIT
// `harness calibrate` as a user runs it: CSV in, JSON or summary out, documented exit codes.
#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "run_process.hpp"
#include "synthetic.hpp"

using namespace hh::calib::test;
using Catch::Matchers::Contains;
using hh::test::run_harness;
using hh::test::TempDir;

namespace {
std::string csv_of(const hh::calib::Samples& raw, const std::string& header = "x,y,z") {
  std::string s = header + "\n";
  for (Eigen::Index i = 0; i < raw.cols(); ++i)
    s += fmt::format("{:.9f},{:.9f},{:.9f}\n", raw(0, i), raw(1, i), raw(2, i));
  return s;
}
}  // namespace

TEST_CASE("calibrate --json prints one object with every contract key", "[calib][cli]") {
  TempDir dir;
  const std::string file = dir.write("s.csv", csv_of(make_raw(uniform_directions(500, 1), cross_coupled_truth(), 2)));
  const auto r = run_harness({"calibrate", file, "--json", "--noise-sigma", "0.05"});
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);  // throws unless stdout is exactly one JSON document
  for (const char* key : {"model", "n_samples", "n_used", "outliers", "Kc", "bc", "H0", "coverage", "residual_rms_uT",
                          "residual_max_uT", "sigma_Kc", "sigma_bc", "predicted_sigma_offset_nT",
                          "predicted_sigma_scale_ppm", "chi2_p", "selection", "warnings"})
    CHECK(j.contains(key));
  CHECK(j["model"] == "full");
  CHECK(j["n_samples"] == 500);
  CHECK(j["Kc"].size() == 3);
  CHECK(j["Kc"][0].size() == 3);
  CHECK(j["chi2_p"].is_number());
  CHECK(j["selection"].is_null());
  CHECK(j["coverage"].get<double>() > 0.9);
}

TEST_CASE("calibrate reads columns by name in any order and case, skips comments, reads stdin", "[calib][cli]") {
  const auto raw = make_raw(uniform_directions(300, 3), hu2019_slide_truth(), 4);
  std::string shuffled = "# exported by a logger\nT_S, Z ,x,Y,extra\n";
  for (Eigen::Index i = 0; i < raw.cols(); ++i)
    shuffled += fmt::format("{},{:.9f},{:.9f},{:.9f},abc\n", i, raw(2, i), raw(0, i), raw(1, i));
  const auto a = run_harness({"calibrate", "-", "--json", "--model", "diagonal"}, shuffled);
  const auto b = run_harness({"calibrate", "-", "--json", "--model", "diagonal"}, csv_of(raw));
  REQUIRE(a.exit_code == 0);
  REQUIRE(b.exit_code == 0);
  CHECK(nlohmann::json::parse(a.out)["Kc"] == nlohmann::json::parse(b.out)["Kc"]);
}

TEST_CASE("calibrate --robust lists the outliers' 0-based data-row indices", "[calib][cli]") {
  auto raw = make_raw(uniform_directions(1000, 5), cross_coupled_truth(), 6);
  raw.col(10) += Eigen::Vector3d(60, 0, 0);
  raw.col(500) += Eigen::Vector3d(0, -45, 20);
  TempDir dir;
  // A comment line between data rows must not shift the indices.
  std::string csv = csv_of(raw);
  csv.insert(csv.find('\n', 200) + 1, "# note\n");
  const auto r = run_harness({"calibrate", dir.write("o.csv", csv), "--json", "--robust"});
  REQUIRE(r.exit_code == 0);
  const auto outliers = nlohmann::json::parse(r.out)["outliers"].get<std::vector<int>>();
  CHECK(std::find(outliers.begin(), outliers.end(), 10) != outliers.end());
  CHECK(std::find(outliers.begin(), outliers.end(), 500) != outliers.end());
}

TEST_CASE("calibrate prints the summary laid out like Hu et al. 2019 without --json", "[calib][cli]") {
  const auto r =
      run_harness({"calibrate", "-"}, csv_of(make_raw(uniform_directions(300, 7), hu2019_slide_truth(), 8)));
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.out, Contains("Kc") && Contains("bc (µT)") && Contains("H0 =") && Contains("coverage ="));
}

TEST_CASE("malformed CSVs exit 2 naming the file and line, undetermined data exit 3", "[calib][cli]") {
  TempDir dir;
  const std::string good = csv_of(make_raw(uniform_directions(50, 9), cross_coupled_truth(), 10));
  struct Case {
    std::string name, content;
    int code;
    std::string message;
  };
  std::string text_field = good;
  text_field.replace(text_field.find('\n', 40) + 1, 4, "abc,");  // line 3 starts with text
  const std::vector<Case> cases = {
      {"text.csv", text_field, 2, "text.csv:3: column 'x'"},
      {"nocol.csv", "x,y,w\n1,2,3\n", 2, "nocol.csv:1: missing column 'z'"},
      {"empty.csv", "", 2, "empty.csv: no header row"},
      {"comments.csv", "# only a comment\n\n", 2, "no header row"},
      {"shortrow.csv", "x,y,z\n1,2,3\n4,5\n", 2, "shortrow.csv:3: expected at least 3 fields, got 2"},
      {"nan.csv", "x,y,z\n1,2,3\n4,nan,6\n", 3, "nan.csv:3: column 'y': non-finite value 'nan'"},
      {"huge.csv", "x,y,z\n1,2,1e999\n", 2, "huge.csv:2: column 'z': '1e999' is out of range"},
      {"header_only.csv", "x,y,z\n", 3, "needs more than 9 samples; got 0"},
      {"tooshort.csv", "x,y,z\n1,2,3\n4,5,6\n7,8,9\n", 3, "got 3"},
  };
  for (const auto& c : cases) {
    INFO(c.name);
    const auto r = run_harness({"calibrate", dir.write(c.name, c.content), "--json"});
    CHECK(r.exit_code == c.code);
    CHECK_THAT(r.err, Contains(c.message));
    CHECK(r.out.empty());
  }
  const auto missing = run_harness({"calibrate", dir.path() + "/does-not-exist.csv"});
  CHECK(missing.exit_code == 2);
  CHECK_THAT(missing.err, Contains("does-not-exist.csv: cannot open"));
}

TEST_CASE("calibrate refuses planar data and low coverage with exit 3", "[calib][cli]") {
  const auto planar =
      run_harness({"calibrate", "-"}, csv_of(make_raw(rotation_about_z(400, 20), cross_coupled_truth(), 11)));
  CHECK(planar.exit_code == 3);
  CHECK_THAT(planar.err, Contains("planar"));
  const auto cap = run_harness({"calibrate", "-", "--min-coverage", "0.95"},
                               csv_of(make_raw(directions_missing_cap(400, 90, 12), cross_coupled_truth(), 13)));
  CHECK(cap.exit_code == 3);
  CHECK_THAT(cap.err, Contains("coverage"));
}

TEST_CASE("calibrate usage errors exit 2", "[calib][cli]") {
  CHECK(run_harness({"calibrate", "-", "--model", "spherical"}, "x,y,z\n").exit_code == 2);
  CHECK(run_harness({"calibrate", "-", "--field-magnitude", "-3"}, "x,y,z\n").exit_code == 2);
  CHECK(run_harness({"calibrate"}).exit_code == 2);
  const auto help = run_harness({"calibrate", "--help"});
  CHECK(help.exit_code == 0);
  CHECK_THAT(help.out, Contains("--field-magnitude") && Contains("--robust") && Contains("--min-coverage") &&
                           Contains("--noise-sigma") && Contains("--json") && Contains("--model"));
}
