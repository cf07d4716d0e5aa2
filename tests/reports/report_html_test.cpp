// SPDX-License-Identifier: MIT
// The report's HTML pieces: ids, events counted per kind, the verdict banner's margins, the table pass, the
// equal-area projection, and the whole page of a run of known truth.
#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include "analysis/analyse.hpp"
#include "common/html_escape.hpp"
#include "metrology/parameters.hpp"
#include "reports/events_section.hpp"
#include "reports/html_report.hpp"
#include "reports/html_tables.hpp"
#include "reports/identity_section.hpp"
#include "reports/report_ids.hpp"
#include "reports/results_json.hpp"
#include "reports/sphere_view.hpp"
#include "reports/svg_plot.hpp"
#include "reports/uncertainty_section.hpp"
#include "reports/verdict_banner.hpp"
#include "run_process.hpp"
#include "store/run_store.hpp"
#include "synthetic_run.hpp"

using namespace hh;
using namespace hh::reports;

namespace {

std::size_t count(const std::string& haystack, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t pos = haystack.find(needle); pos != std::string::npos; pos = haystack.find(needle, pos + 1)) ++n;
  return n;
}

store::EventRecord event(std::string utc, const char* severity, std::string source, std::string message) {
  return {0, std::move(utc), std::nullopt, *hh::parse_severity(severity), std::move(source), std::move(message)};
}

analysis::Check check(const char* name, double value, double threshold, bool lower_is_better = true) {
  analysis::Check c;
  c.name = *hh::parse_check_name(name);
  c.value = value;
  c.threshold = threshold;
  c.lower_is_better = lower_is_better;
  c.pass = std::isfinite(value) && (lower_is_better ? value <= threshold : value >= threshold);
  return c;
}

}  // namespace

TEST_CASE("section ids keep letters, digits and '-', and write every other byte as _XX", "[reports]") {
  CHECK(section_id("sensor", "rm3100") == "sensor-rm3100");
  CHECK(section_id("budget", "MMC-5983") == "budget-MMC-5983");
  CHECK(id_safe("rm 3100") == "rm_203100");
  CHECK(id_safe("a\"><script>") == "a_22_3E_3Cscript_3E");
  CHECK(id_safe("µ") == "_C2_B5");
  // '_' is escaped too, so the mapping is one to one: "a b" and "a_20b" get different ids.
  CHECK(id_safe("a_20b") == "a_5F20b");
  CHECK(id_safe("a b") != id_safe("a_20b"));
}

TEST_CASE("routine events are counted per source and kind, warnings and errors listed in time order", "[reports]") {
  CHECK(event_kind("polarity + -> -") == "polarity");
  CHECK(event_kind("run started: 733 set points") == "run started");
  CHECK(event_kind("coils off as requested: outputs off, relays open") == "coils off as requested");
  CHECK(event_kind("42") == "(other)");
  const std::vector<store::EventRecord> events{
      event("2026-01-01T00:00:03Z", "info", "cage:x", "polarity + -> -"),
      event("2026-01-01T00:00:01Z", "info", "runner", "run started: 3 set points"),
      event("2026-01-01T00:00:05Z", "warning", "cage:y", "retry 1 of 3: timeout"),
      event("2026-01-01T00:00:04Z", "info", "cage:x", "polarity - -> +"),
      event("2026-01-01T00:00:02Z", "error", "runner", "run failed: <bus> & gone"),
      event("2026-01-01T00:00:09Z", "info", "cage:cage", "coils off as requested: outputs off, relays open"),
      event("2026-01-01T00:00:08Z", "info", "cage:x", "polarity + -> -"),
  };
  const auto counts = routine_event_counts(events);
  REQUIRE(counts.size() == 3);
  CHECK(counts[0].source == "cage:x");
  CHECK(counts[0].kind == "polarity");
  CHECK(counts[0].count == 3);
  CHECK(counts[0].first_utc == "2026-01-01T00:00:03Z");
  CHECK(counts[0].last_utc == "2026-01-01T00:00:08Z");
  CHECK(counts[1].kind == "run started");
  CHECK(counts[1].count == 1);
  CHECK(counts[2].kind == "coils off as requested");
  const auto notable = notable_events(events);
  REQUIRE(notable.size() == 2);
  CHECK(notable[0].severity == hh::Severity::error);  // 00:00:02 before the warning at 00:00:05
  CHECK(notable[1].severity == hh::Severity::warning);
  const std::string html = events_section(events);
  CHECK(html.rfind("<section id=\"events\">", 0) == 0);
  CHECK(html.find("run failed: &lt;bus&gt; &amp; gone") != std::string::npos);
  CHECK(html.find("<bus>") == std::string::npos);
  CHECK(count(html, "<tr class=\"sev-") == 2);                  // each warning and error its own row
  CHECK(html.find("polarity + -&gt; -") == std::string::npos);  // a routine message is counted, not listed
  CHECK(html.find("<thead>") != std::string::npos);
  CHECK(events_section({}).find("No events") != std::string::npos);
}

TEST_CASE("check margins: headroom positive, a failure by how much it fails", "[reports]") {
  CHECK(check_margin(check("vector_rms_uT", 0.08, 0.06)) == Approx(-0.02));
  CHECK(check_margin_relative(check("vector_rms_uT", 0.08, 0.06)) == Approx(-1.0 / 3));
  CHECK(check_margin(check("vector_rms_uT", 0.05, 0.06)) == Approx(0.01));
  CHECK(check_margin(check("coverage_min", 0.7, 0.9, false)) == Approx(-0.2));
  CHECK(check_margin(check("coverage_min", 0.95, 0.9, false)) == Approx(0.05));
  CHECK(std::isnan(check_margin(check("orbit_rms_uT", NAN, 1))));
  CHECK(std::isnan(check_margin_relative(check("drift_max_uT", 0.1, 0))));
}

TEST_CASE("the verdict banner names each failing check with value, threshold and margin", "[reports]") {
  analysis::RunAnalysis run;
  run.record.meta["status"] = "complete";
  run.verdict = store::Verdict::fail;
  analysis::SensorAnalysis a;
  a.name = "rm<3100>";
  a.checks = {check("vector_rms_uT", 0.08, 0.06), check("coverage_min", 0.95, 0.9, false),
              check("orbit_rms_uT", NAN, 1)};
  a.verdict = store::Verdict::fail;
  a.scores_model = Model::vector;
  analysis::ModelCalibration m;
  m.kind = Model::vector;
  m.ok = true;
  m.accuracy = metrology::ReadingAccuracy{};
  m.accuracy->vector_U95_uT = 0.123;
  m.accuracy->basis = "budget & hold-out";
  a.models.push_back(m);
  run.sensors.push_back(a);
  const std::string html = verdict_banner(run);
  CHECK(html.rfind("<section id=\"verdict\" class=\"banner fail\">", 0) == 0);
  CHECK(html.find("vector_rms_uT</span>: 0.08 against ≤ 0.06, margin -0.02 (-33.3 % of the threshold)") !=
        std::string::npos);
  CHECK(html.find("coverage_min") == std::string::npos);  // passing checks are not listed
  CHECK(html.find("orbit_rms_uT</span>: not computed against ≤ 1 (the value could not be computed)") !=
        std::string::npos);
  CHECK(html.find("Basis: budget &amp; hold-out") != std::string::npos);
  CHECK(html.find("0.123") != std::string::npos);
  CHECK(html.find("href=\"#sensor-rm_3C3100_3E\">rm&lt;3100&gt;</a>") != std::string::npos);

  // An interrupted run: no sensor passes on part of a campaign, whatever its checks say so far.
  run.record.meta["status"] = "interrupted";
  run.sensors[0].checks = {check("vector_rms_uT", 0.05, 0.06)};
  run.sensors[0].verdict = store::Verdict::pass;
  run.verdict = store::Verdict::incomplete;
  CHECK(banner_verdict(run.sensors[0], run.record.status()) == hh::Verdict::incomplete);
  const std::string interrupted = verdict_banner(run);
  CHECK(interrupted.find("class=\"banner incomplete\"") != std::string::npos);
  CHECK(interrupted.find("<td class=\"l incomplete\">incomplete</td>") != std::string::npos);
  CHECK(interrupted.find("none of 1 checks") != std::string::npos);
}

TEST_CASE("a complete run without thresholds is shown as such, not styled as an incomplete one", "[reports]") {
  analysis::RunAnalysis run;
  run.record.meta["status"] = "complete";
  run.verdict = hh::Verdict::no_thresholds;
  analysis::SensorAnalysis a;
  a.name = "rm3100";
  a.verdict = hh::Verdict::no_thresholds;
  run.sensors.push_back(a);
  const std::string html = verdict_banner(run);
  CHECK(html.rfind("<section id=\"verdict\" class=\"banner no-thresholds\"><h2>Verdict: no thresholds</h2>", 0) == 0);
  CHECK(html.find("<td class=\"l no-thresholds\">no thresholds</td>") != std::string::npos);
  CHECK(html.find("incomplete") == std::string::npos);
  CHECK(html.find("no thresholds set") != std::string::npos);
}

TEST_CASE("tables are wrapped to scroll and given a thead, nested tables are left alone", "[reports]") {
  const std::string in =
      "<p>a</p><table><tr><th>h</th></tr><tr><td><table class=\"m\"><tr><td>1</td></tr></table></td></tr></table>"
      "<table><tr><th>k</th><td>v</td></tr></table><div class=\"wide\"><table><thead><tr><th>x</th></tr></thead>"
      "</table></div>";
  const std::string out = finish_tables(in);
  CHECK(out ==
        "<p>a</p><div class=\"wide\"><table><thead><tr><th>h</th></tr></thead><tbody><tr><td><table "
        "class=\"m\"><tr><td>1</td></tr></table></td></tr></tbody></table></div>"
        "<div class=\"wide\"><table><tr><th>k</th><td>v</td></tr></table></div><div class=\"wide\"><table><thead>"
        "<tr><th>x</th></tr></thead></table></div>");
  CHECK(finish_tables("<tablex> <b>") == "<tablex> <b>");
}

TEST_CASE("the direction map's projection is Lambert's azimuthal equal-area, one disc per hemisphere", "[reports]") {
  const auto pole = lambert_equal_area({0, 0, 2});
  CHECK(pole.upper);
  CHECK(std::hypot(pole.x, pole.y) == Approx(0).margin(1e-12));
  const auto equator = lambert_equal_area({1, 0, 0});
  CHECK(equator.upper);
  CHECK(equator.x == Approx(std::sqrt(2.0)));
  const auto below = lambert_equal_area({1, 1, -1});
  CHECK_FALSE(below.upper);
  CHECK(below.x < 0);  // the lower disc is seen from below: +x on the left
  CHECK(below.y > 0);
  CHECK_THROWS_AS(lambert_equal_area({0, 0, 0}), std::invalid_argument);
  // Equal area: of uniformly distributed directions, the share inside radius r of a disc is r²/4 (the cap's
  // 2π(1 − cos θ) = π r² over the sphere's 4π). 200000 directions: the share's σ is below 0.001.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n;
  const double radii[] = {0.5, 1.0, std::sqrt(2.0) - 1e-9};
  std::size_t inside[3] = {0, 0, 0}, upper = 0;
  constexpr int kN = 200000;
  for (int i = 0; i < kN; ++i) {
    const auto p = lambert_equal_area({n(rng), n(rng), n(rng)});
    if (!p.upper) continue;
    ++upper;
    for (int k = 0; k < 3; ++k) inside[k] += std::hypot(p.x, p.y) <= radii[k];
  }
  for (int k = 0; k < 3; ++k)
    CHECK(static_cast<double>(inside[k]) / kN == Approx(radii[k] * radii[k] / 4).margin(0.004));
  CHECK(static_cast<double>(upper) / kN == Approx(0.5).margin(0.004));
}

TEST_CASE("the report of a run of known truth has every section id, identity and a working page", "[reports]") {
  hh::test::TempDir dir;
  {
    store::RunStore s = store::RunStore::create(dir.path(), false);
    hh::test::SyntheticOptions options;
    options.extra_steps = true;
    hh::test::fill(s, hh::test::sensor_truth(), R"({"rm3100": {"vector_rms_uT": 0.06, "vector_p95_uT": 0.1}})",
                   options);
    s.set_meta("scenario_text", "[campaign]\nname = \"unit <test>\"\n");
    s.set_meta("sensor.rm3100.description", "RM3100 at 0x20 on MCP2221A SN 0042 (simulated)");
    s.set_meta("sensor.rm3100.settings",
               R"({"sensor":"rm3100","address":32,"cycle_count":[200,200,200],"mode":"single","tmrc":150})");
    s.set_meta("supplies", R"j([{"axis":"x","name":"riden-rd6006","model":"Riden RD6006 (id 60062)",)j"
                           R"j("model_code":60062,"detail":"serial 00001234, firmware 1.28"}])j");
  }
  analysis::RunAnalysis run = analysis::analyse(analysis::load_run(dir.path()));
  const std::string html = html_report(run);
  for (const char* id : {"verdict", "provenance", "sensor-rm3100", "calibrations-rm3100", "budget-rm3100",
                         "linearity-rm3100", "sphere3d-rm3100", "direction-error-rm3100", "events"}) {
    INFO(id);
    CHECK(count(html, std::string("id=\"") + id + "\"") == 1);
  }
  CHECK(html.find("MCP2221A SN 0042 (simulated)") != std::string::npos);
  CHECK(html.find("0x20") != std::string::npos);
  CHECK(html.find("200 / 200 / 200") != std::string::npos);
  CHECK(html.find("serial 00001234, firmware 1.28") != std::string::npos);
  CHECK(html.find("<canvas class=\"sphere3d\"") != std::string::npos);
  CHECK(html.find("id=\"sphere3d-rm3100-data\"") != std::string::npos);
  CHECK(html.find("vector_p95_uT = 0.1") != std::string::npos);  // the threshold drawn on the residual plot
  // The scenario text: collapsed on screen, and a copy for print.
  CHECK(count(html, "name = &quot;unit &lt;test&gt;&quot;") == 2);
  CHECK(html.find("<div class=\"print-only\"><h3>Scenario file as run</h3><pre>") != std::string::npos);
  CHECK(count(html, "<table") == count(html, "</table>"));
  CHECK(count(html, "<div class=\"wide\"><table") >= 5);
  CHECK(html.find("http://") == html.find("http://www.w3.org/2000/svg"));  // nothing fetched from a network

  const auto identity = sensor_identity_json(run.record, "rm3100");
  CHECK(identity["chip"] == "rm3100");
  CHECK(identity["address"] == "0x20");
  CHECK(identity["bridge"] == "MCP2221A SN 0042 (simulated)");
  CHECK(identity["settings"]["cycle_count"][0] == 200);
  CHECK(supplies_json(run.record)[0]["model_code"] == 60062);
  const nlohmann::json results = results_json(run);
  CHECK(results["run"]["supplies"][0]["detail"] == "serial 00001234, firmware 1.28");
  CHECK(results["sensors"]["rm3100"]["identity"]["bridge"] == "MCP2221A SN 0042 (simulated)");
  CHECK(results["sensors"]["rm3100"]["identity"]["settings"]["tmrc"] == 150);

  // A sensor whose name is unsafe in an id and in HTML: escaped in text, written as _XX in ids.
  run.sensors[0].name = "rm 3100<&>";
  const std::string odd = html_report(run);
  CHECK(odd.find("id=\"sensor-rm_203100_3C_26_3E\"") != std::string::npos);
  CHECK(odd.find("id=\"direction-error-rm_203100_3C_26_3E\"") != std::string::npos);
  CHECK(odd.find("Sensor rm 3100&lt;&amp;&gt;") != std::string::npos);
  CHECK(odd.find("rm 3100<&>") == std::string::npos);
}

TEST_CASE("a run store from before identities were recorded still renders, saying what is missing", "[reports]") {
  analysis::RunRecord old;
  CHECK(supplies_json(old).is_null());
  const auto identity = sensor_identity_json(old, "rm3100");
  CHECK(identity["description"].is_null());
  CHECK(identity["chip"].is_null());
  CHECK(identity["settings"].is_null());
  CHECK(supplies_table(old).find("Not recorded") != std::string::npos);
  CHECK(sensor_identity_table(old, "rm3100").find("not recorded") != std::string::npos);
  // A value that is not JSON is shown as the text it is, not refused.
  old.meta["sensor.rm3100.settings"] = "cycle count 200";
  CHECK(sensor_identity_table(old, "rm3100").find("cycle count 200") != std::string::npos);
}

TEST_CASE("the bridge is the run's record of it; a store from before that record, the description's bus",
          "[reports]") {
  analysis::RunRecord r;
  r.meta[store::meta_key::sensor_description("rm3100")] = "RM3100 at 0x20 on MCP2221A SN 0042 (/dev/hidraw1)";
  CHECK(sensor_identity_json(r, "rm3100")["bridge"] == "MCP2221A SN 0042 (/dev/hidraw1)");
  r.meta[store::meta_key::sensor_bridge("rm3100")] = "MCP2221A SN 0099 (/dev/hidraw2)";
  CHECK(sensor_identity_json(r, "rm3100")["bridge"] == "MCP2221A SN 0099 (/dev/hidraw2)");
  CHECK(sensor_identity_json(r, "mmc5983")["bridge"].is_null());
}

TEST_CASE("the summary gives a recurring model warning one line per sensor, linked to the warnings in full",
          "[reports]") {
  hh::test::TempDir dir;
  {
    store::RunStore s = store::RunStore::create(dir.path(), false);
    hh::test::fill(s, hh::test::sensor_truth(), R"({"rm3100": {"vector_rms_uT": 0.06}})", {});
  }
  analysis::RunAnalysis run = analysis::analyse(analysis::load_run(dir.path()));
  auto& a = run.sensors.at(0);
  a.diagnostics.warnings = {{analysis::WarningKind::residual_structure, "the null set points' residuals are 4x"},
                            {analysis::WarningKind::residual_structure, "the sphere_sweep set points' residuals 3x"},
                            {analysis::WarningKind::residual_structure, "the orbit_replay set points' residuals 2x"},
                            {analysis::WarningKind::linearity, "the scale error changes with the magnitude"}};
  run.warnings = {"rm3100: 2 flagged samples excluded from every fit and score"};
  for (const auto& w : a.diagnostics.warnings)
    run.warnings.push_back(a.name + ": " + analysis::to_string(w.kind) + ": " + w.message);
  const std::string html = html_report(run);
  const std::string summary =
      html.substr(html.find("<h3>Warnings</h3>"), html.find("id=\"sensor-rm3100\"") - html.find("<h3>Warnings</h3>"));
  CHECK(count(summary, "<li>") == 3);
  CHECK(summary.find("2 flagged samples excluded") != std::string::npos);
  CHECK(summary.find("rm3100: linearity: the scale error changes with the magnitude") != std::string::npos);
  CHECK(summary.find("rm3100: residual_structure in 3 parts of the campaign") != std::string::npos);
  CHECK(summary.find("href=\"#diagnostics-rm3100\"") != std::string::npos);
  CHECK(summary.find("orbit_replay") == std::string::npos);
  // In full under the sensor, at the id the summary links to.
  const std::size_t under = html.find("id=\"diagnostics-rm3100\"");
  REQUIRE(under != std::string::npos);
  for (const auto& w : a.diagnostics.warnings)
    CHECK(html.find(hh::html_escape(w.message), under) != std::string::npos);
}

TEST_CASE("the budget table shows each line's share of each figure's variance; a cage-dominated run, the cage's",
          "[reports][budget]") {
  const auto analysed = [](const std::string& uncertainty) {
    hh::test::TempDir dir;
    {
      store::RunStore s = store::RunStore::create(dir.path(), false);
      hh::test::SyntheticOptions options;
      options.cage_text = hh::test::cage_text(uncertainty);
      hh::test::fill(s, hh::test::sensor_truth(), R"({"rm3100": {"vector_rms_uT": 0.06}})", options);
    }
    return analysis::analyse(analysis::load_run(dir.path()));
  };
  // A cage stated to 0.3 % (what a cage known from its drawings is): its coil matrix sets every scale σ.
  const analysis::RunAnalysis cage_run = analysed(R"([uncertainty]
matrix_relative_sigma = 0.003
ambient_sigma_uT = [0.05, 0.05, 0.05]
source = "drawings"
)");
  // A cage stated to 1 ppm: its coil matrix sets none of them (the supplies' resolution and the noise do).
  const analysis::RunAnalysis noise_run = analysed(R"([uncertainty]
matrix_relative_sigma = 1e-6
ambient_sigma_uT = [1e-5, 1e-5, 1e-5]
source = "near perfect"
)");
  for (const analysis::RunAnalysis* run : {&cage_run, &noise_run}) {
    const analysis::SensorAnalysis& a = run->sensors.at(0);
    int budgets = 0;
    for (const auto& m : a.models) {
      if (!m.ok || !m.budget) continue;
      ++budgets;
      INFO(hh::to_string(m.kind));
      const metrology::SourceFigures& total = m.budget->line("total").figures;
      metrology::FigureVariances sum = metrology::FigureVariances::Zero();
      for (const auto& l : m.budget->lines)
        if (l.source != "total") sum += metrology::variance_shares(l.figures, total);
      const metrology::FigureVariances t = metrology::figure_variances(total);
      for (Eigen::Index k = 0; k < sum.size(); ++k)
        if (t(k) > 0) CHECK(sum(k) == Approx(1.0).margin(1e-9));
      CHECK(metrology::variance_shares(total, total).isOnes());
    }
    CHECK(budgets >= 2);
  }
  const auto scale_share = [](const analysis::RunAnalysis& run, const char* source) {
    const analysis::ModelCalibration* m = run.sensors.at(0).model(hh::Model::vector);
    REQUIRE(m);
    REQUIRE(m->budget);
    return metrology::variance_shares(m->budget->line(source).figures, m->budget->line("total").figures);
  };
  for (Eigen::Index k = 3; k < 6; ++k) {
    CHECK(scale_share(cage_run, "cage_coil_matrix")(k) > 0.9);
    CHECK(scale_share(noise_run, "cage_coil_matrix")(k) < 0.01);
  }
  // The page: a share under every figure, and the largest named at once.
  const std::string html = uncertainty_section(cage_run.sensors.at(0), cage_run);
  const std::size_t vector = html.find("<h4>vector</h4>");
  REQUIRE(vector != std::string::npos);
  const std::size_t largest = html.find("Largest share of the variance", vector);
  REQUIRE(largest != std::string::npos);
  const std::string sentence = html.substr(largest, html.find("</p>", largest) - largest);
  CHECK_THAT(sentence, Catch::Matchers::Contains("scale: cage_coil_matrix ("));
  CHECK_THAT(sentence, Catch::Matchers::Contains("angle: cage_coil_matrix ("));
  CHECK(html.find("100, 100, 100 %", vector) != std::string::npos);  // the total line's
  const std::string quiet = uncertainty_section(noise_run.sensors.at(0), noise_run);
  const std::size_t q = quiet.find("Largest share", quiet.find("<h4>vector</h4>"));
  REQUIRE(q != std::string::npos);
  CHECK(quiet.substr(q, quiet.find("</p>", q) - q).find("cage_coil_matrix") == std::string::npos);
}
