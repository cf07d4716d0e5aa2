// results.json and report.html rendered from the analysis of a run of known truth.
#include "reports/results_json.hpp"

#include <fstream>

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

TEST_CASE("results.json carries the contract keys; report.html every section, escaped", "[reports]") {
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
