// SPDX-License-Identifier: MIT
// results.json and report.html rendered from the analysis of a run of known truth.
#include "reports/results_json.hpp"

#include <fstream>
#include <set>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "reports/write_reports.hpp"
#include "run_process.hpp"
#include "store/run_store.hpp"
#include "synthetic_run.hpp"

using namespace hh;
using hh::test::fill;
using hh::test::sensor_truth;
using hh::test::TempDir;

TEST_CASE("results.json carries the contract keys, report.html every section, escaped", "[reports]") {
  TempDir dir;
  {
    store::RunStore s = store::RunStore::create(dir.path(), false);
    fill(s, sensor_truth(), R"({"rm3100": {"vector_rms_uT": 0.06}})");
    s.set_meta("scenario_sha256", "abc123");
  }
  const auto written = reports::write_reports(dir.path());
  const auto j = nlohmann::json::parse(std::ifstream(written.results_json));
  CHECK(j["run"]["status"] == "complete");
  CHECK(j["run"]["scenario_sha256"] == "abc123");
  for (const char* model : {"diagonal", "full", "known_magnitude", "vector"}) {
    INFO(model);
    const auto& c = j["sensors"]["rm3100"]["calibration"][model];
    CHECK(c["Kc"].size() == 3);
    CHECK(c["bc"].size() == 3);
    CHECK(c["H0"].is_number());
    CHECK(c["coverage"].is_number());
    const auto& sc = j["sensors"]["rm3100"]["scores"][model];
    CHECK(sc["magnitude_rms_uT"].is_number());
    CHECK(sc["vector_rms_uT"].is_number());
    CHECK(sc["angle_rms_deg"].is_number());
  }
  CHECK(j["sensors"]["rm3100"]["verdict"] == "pass");
  std::ifstream in(written.report_html);
  const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* id : {"id=\"provenance\"", "id=\"summary\"", "id=\"sensor-rm3100\"", "id=\"events\""})
    CHECK(html.find(id) != std::string::npos);
  CHECK(html.find("unit &lt;test&gt;") != std::string::npos);
  CHECK(html.find("unit <test>") == std::string::npos);
  CHECK(html.find("http://") == html.find("http://www.w3.org/2000/svg"));  // no link but the SVG namespace
}

TEST_CASE("results.json schema 2: budgets, accuracy, step scores and chip truth with their shapes", "[reports]") {
  TempDir dir;
  {
    store::RunStore s = store::RunStore::create(dir.path(), false);
    test::SyntheticOptions o;
    o.extra_steps = true;
    o.cage_text = test::cage_text(
        "[uncertainty]\nmatrix_relative_sigma = 0.0005\nambient_sigma_uT = [0.05, 0.05, 0.05]\n"
        "source = \"certificate 42\"\n");
    fill(s, sensor_truth(), R"({"rm3100": {"vector_U95_uT": 5.0}})", o);
  }
  const auto written = reports::write_reports(dir.path());
  const auto j = nlohmann::json::parse(std::ifstream(written.results_json));
  CHECK(j["schema"] == "helmholtz-harness-results/3");
  const auto& s = j["sensors"]["rm3100"];
  const std::set<std::string> sources = {"noise", "cage_coil_matrix", "cage_ambient", "supply_current",
                                         "drift", "reference",        "temperature"};
  for (const char* model : {"diagonal", "full", "known_magnitude", "vector"}) {
    INFO(model);
    const auto& c = s["calibration"][model];
    REQUIRE(c["sigma_total_Kc"].size() == 3);
    for (const auto& row : c["sigma_total_Kc"]) CHECK(row.size() == 3);
    CHECK(c["sigma_total_bc"].size() == 3);
    CHECK(c["sigma_Kc"].size() == 3);
    const auto& b = s["budget"][model];
    REQUIRE(b.is_array());
    REQUIRE(b.size() >= 2);
    for (std::size_t i = 0; i < b.size(); ++i) {
      const auto& l = b[i];
      if (i + 1 < b.size())
        CHECK(sources.count(l["source"].get<std::string>()) == 1);
      else
        CHECK(l["source"] == "total");
      CHECK(l["offset_nT"].size() == 3);
      CHECK(l["scale_ppm"].size() == 3);
      CHECK(l["angle_arcsec"].is_number());
    }
    const auto& a = s["accuracy"][model];
    CHECK(a["vector_U95_uT"].get<double>() > 0);
    CHECK(a["magnitude_U95_uT"].get<double>() > 0);
    CHECK(a["angle_U95_deg"].get<double>() > 0);
    CHECK(a["basis"].get<std::string>().find("certificate 42") != std::string::npos);
  }
  const auto& lin = s["scores"]["linearity"];
  CHECK(lin["magnitudes_uT"].size() == 8);
  CHECK(lin["scale_error_ppm"].size() == 8);
  CHECK(lin["slope_ppm_per_10uT"].is_number());
  CHECK(lin["max_deviation_nT"].is_number());
  CHECK(s["scores"]["zero_field"]["offset_nT"].size() == 3);
  CHECK(s["scores"]["zero_field"]["sigma_nT"].size() == 3);
  CHECK(s["scores"]["axis_sweeps"]["scale_error_ppm"].size() == 3);
  CHECK(s["scores"]["axis_sweeps"]["orthogonality_arcsec"].size() == 3);
  CHECK(s["sim_truth"]["chip"]["Kc"].size() == 3);
  CHECK(s["sim_truth"]["chip"]["bc"].size() == 3);
  CHECK(s["checks"][0]["name"] == "vector_U95_uT");
  CHECK(s["verdict_basis"].get<std::string>().find("certificate 42") != std::string::npos);

  std::ifstream in(written.report_html);
  const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* text : {"id=\"budget-rm3100\"", "cage_coil_matrix", "certificate 42", "id=\"linearity-rm3100\"",
                           "Zero-field offset", "Axis sweeps"})
    CHECK(html.find(text) != std::string::npos);
}
