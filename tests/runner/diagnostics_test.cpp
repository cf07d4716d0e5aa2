// SPDX-License-Identifier: MIT
// The harness against a simulator that is not its model (issue 11): the settle check, ambient steps,
// temperature coefficients and the truth through the same thresholds, on simulated campaigns of the three
// profiles. Exact counts are for these seeds; docs/simulation.md has the Monte-Carlo figures.
#include <map>
#include <set>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "analysis/analyse.hpp"
#include "analysis/temperature_coefficients.hpp"
#include "common/file_text.hpp"
#include "reports/html_report.hpp"
#include "reports/results_json.hpp"
#include "run_process.hpp"
#include "runner/campaign_runner.hpp"

using namespace hh;
using hh::test::TempDir;

namespace {

// A short campaign: a sphere sweep, magnitude steps and ambient checks, the validation campaign's timing.
std::string short_scenario() {
  return std::string(R"(
[campaign]
name = "diagnostics"
cage = ")") +
         HARNESS_SOURCE_DIR + R"(/cage/examples/sim.toml"
sample_rate_Hz = 10
holdout = 0.2
[campaign.defaults]
settle_s = 0.5
dwell_s = 1.0
[campaign.sensors.rm3100]
cycle_count = 200
[campaign.sensors.mmc5983]
bandwidth_Hz = 100
set_reset = true
[[step]]
kind = "ambient_check"
every = 25
dwell_s = 3.0
[[step]]
kind = "sphere_sweep"
directions = 150
magnitude_uT = 45
[[step]]
kind = "magnitude_steps"
direction = [1, 1, 1]
magnitudes_uT = [10, 30, 60, 90]
)";
}

analysis::RunAnalysis run_and_analyse(const std::filesystem::path& scenario, const std::string& profile,
                                      std::uint64_t seed, const std::string& out) {
  runner::RunRequest r;
  r.scenario_file = scenario;
  r.sim = true;
  r.sim_profile = profile;
  r.seed = seed;
  r.out_dir = out;
  r.progress = false;
  const runner::RunOutcome o = runner::run_campaign(r);
  REQUIRE(o.status() == store::RunStatus::complete);
  return analysis::analyse(analysis::load_run(std::filesystem::path(out)));
}

std::string validation() { return std::string(HARNESS_SOURCE_DIR) + "/scenarios/validation.toml"; }

// The checks the estimate passes where the truth fails, by name.
std::set<std::string> passes_where_truth_fails(const analysis::SensorAnalysis& s) {
  REQUIRE(s.truth_checks.size() == s.checks.size());
  std::set<std::string> out;
  for (std::size_t i = 0; i < s.checks.size(); ++i) {
    CHECK(s.checks[i].name == s.truth_checks[i].name);
    if (!s.truth_checks[i].pass && s.checks[i].pass) {
      out.insert(to_string(s.checks[i].name));
      // Its claim is narrowed to the set points it was scored on.
      CHECK_THAT(s.checks[i].detail, Catch::Matchers::Contains("passes at the set points it was scored on only"));
    }
  }
  // Each is named in a warning.
  std::set<std::string> warned;
  for (const auto& w : s.diagnostics.warnings)
    if (w.kind == analysis::WarningKind::truth_fails) warned.insert(w.message.substr(0, w.message.find(' ')));
  CHECK(warned == out);
  return out;
}

void require_no_pass_where_truth_fails(const analysis::SensorAnalysis& s) {
  INFO(s.name);
  CHECK(passes_where_truth_fails(s).empty());
}

}  // namespace

TEST_CASE("ideal and realistic: the settle check passes and at most one set point in twelve campaigns fails alone",
          "[runner][sim][diagnostics]") {
  TempDir dir;
  const auto scenario = dir.write("s.toml", short_scenario());
  // A set point fails on its own at the per-set-point threshold of a 1 % false alarm per campaign (or when an
  // ambient step falls inside its dwell, without a transient that follows the steps): over these 12 campaigns
  // two or more such set points have a chance of about 0.6 % when the threshold holds its rate.
  std::size_t failed_alone = 0;
  for (const std::string profile : {"ideal", "realistic"})
    for (const std::uint64_t seed : {1, 2, 3}) {
      const auto run = run_and_analyse(scenario, profile, seed, dir.path() + "/" + profile + std::to_string(seed));
      REQUIRE(run.sensors.size() == 2);
      for (const auto& s : run.sensors) {
        INFO(profile << " seed " << seed << " " << s.name);
        const auto& c = s.diagnostics.settle;
        CHECK(c.n_checked == 162);
        CHECK(c.pass());
        failed_alone += c.failed.size();
        REQUIRE(c.transient_sigma);
        CHECK(std::abs(*c.transient_fraction) < 5 * *c.transient_sigma);
      }
      CHECK(run.diagnostics.ambient_steps.steps.empty());
    }
  CHECK(failed_alone <= 1);
}

TEST_CASE("harsh: the run completes, the too-short settle and the ambient steps are flagged in the report",
          "[runner][sim][diagnostics]") {
  TempDir dir;
  for (const std::uint64_t seed : {2, 5}) {
    const std::string out = dir.path() + "/harsh" + std::to_string(seed);
    const auto run = run_and_analyse(validation(), "harsh", seed, out);
    for (const auto& s : run.sensors) {
      INFO("seed " << seed << " " << s.name);
      CHECK_FALSE(s.diagnostics.settle.pass());
      CHECK(s.diagnostics.settle.failed.size() > 10);
      // The eddy tail opposes the step: the first third reads less of it than the last.
      CHECK(*s.diagnostics.settle.transient_fraction > 0);
    }
    // Each step found lies between two checks that have a true step between them.
    const auto& found = run.diagnostics.ambient_steps.steps;
    REQUIRE_FALSE(found.empty());
    std::vector<double> truth;
    for (const auto& st : run.record.truth.cage->details.at("ambient_steps")) truth.push_back(st.at("t_s"));
    for (const auto& f : found) {
      bool true_step = false;
      for (const double t : truth) true_step = true_step || (t > f.t_before_s - 3 && t < f.t_after_s + 3);
      INFO("step between t = " << f.t_before_s << " and " << f.t_after_s << " s");
      CHECK(true_step);
    }
    CHECK_FALSE(run.diagnostics.ambient_steps.affected_setpoints.empty());
    const std::string html = reports::html_report(run);
    CHECK(html.find("Settle check") != std::string::npos);
    CHECK(html.find("a settling transient follows the commanded steps") != std::string::npos);
    CHECK(html.find("Ambient steps") != std::string::npos);
    CHECK(html.find("the ambient field stepped by") != std::string::npos);
    const nlohmann::json j = reports::results_json(run);
    std::set<std::string> kinds;
    for (const auto& w : j["sensors"]["rm3100"]["diagnostics"]["warnings"]) kinds.insert(w["kind"]);
    for (const auto& w : j["diagnostics"]["warnings"]) kinds.insert(w["kind"]);
    CHECK(kinds.count("settle"));
    CHECK(kinds.count("ambient_step"));
    CHECK(j["sensors"]["mmc5983"]["diagnostics"]["settle"]["pass"] == false);
    CHECK(j["diagnostics"]["ambient_steps"]["steps"].size() == found.size());
    for (const auto& s : run.sensors) require_no_pass_where_truth_fails(s);
  }
}

// A finding, not a wish: on realistic the RM3100's 0.5 % nonlinearity (its datasheet figure) puts the true linear
// calibration's hold-out |B| and vector errors just above the validation thresholds (0.03 and 0.05 µT), while the
// fitted calibration absorbs part of the nonlinearity at the sweep's one magnitude and passes. The analysis warns
// about each such check; the MMC5983MA (0.1 %) has none.
TEST_CASE("realistic: a check that passes where the truth fails it is warned about", "[runner][sim][diagnostics]") {
  TempDir dir;
  // Which checks, at which seed, depends on the seed's noise; what holds is that each one is warned about
  // (passes_where_truth_fails checks the warnings), that only the RM3100's nonlinearity-sensitive scores are
  // among them, and that within eight seeds the finding shows at all (with the cage's polarity offset drawn
  // from its statement, first at seed 4).
  const std::set<std::string> sensitive = {"magnitude_rms_uT", "vector_rms_uT", "orbit_rms_uT"};
  std::size_t rm3100_found = 0;
  for (std::uint64_t seed = 1; seed <= 8 && (seed <= 3 || rm3100_found == 0); ++seed) {
    const auto run = run_and_analyse(validation(), "realistic", seed, dir.path() + "/r" + std::to_string(seed));
    for (const auto& s : run.sensors) {
      INFO("seed " << seed << " " << s.name);
      const std::set<std::string> found = passes_where_truth_fails(s);
      // The budget's temperature line: the MMC5983MA measures its board's warm-up (its coefficients not
      // determined here, so at the assumed 3e-4/°C); the RM3100 has no temperature channel.
      const analysis::ModelCalibration* v = s.model(Model::vector);
      REQUIRE(v);
      REQUIRE(v->budget);
      const auto& temperature = v->budget->line("temperature");
      if (s.name == "mmc5983") {
        CHECK(temperature.figures.scale_ppm.maxCoeff() > 1);
        CHECK(temperature.figures.scale_ppm.maxCoeff() < 1000);
        // 20 minutes from power-on: the board's warm-up spans less than the 2 °C the coefficients need.
        CHECK_FALSE(s.diagnostics.temperature.estimated);
        CHECK_THAT(s.diagnostics.temperature.reason, Catch::Matchers::Contains("below the 2.0 °C needed"));
      } else {
        CHECK(temperature.covariance.isZero());
      }
      if (s.name != "rm3100") {
        CHECK(found.empty());
        continue;
      }
      for (const auto& name : found) CHECK(sensitive.count(name) == 1);
      rm3100_found += found.size();
    }
  }
  CHECK(rm3100_found > 0);
}

// The temperature coefficients need a design in which the board's temperature is not a function of the field
// direction: bench/runner/tempco.toml visits the sphere 20 times over 45 minutes and determines them; the same
// 600 set points as one low-slew sweep tie the direction to time as the warm-up is tied to it, and the analysis
// says "not determined" (docs/simulation.md has the Monte-Carlo figures of both).
TEST_CASE("realistic: temperature coefficients from interleaved sweeps and not determined from one low-slew sweep",
          "[runner][sim][diagnostics]") {
  TempDir dir;
  const std::string bench = std::string(HARNESS_SOURCE_DIR) + "/bench/runner/tempco.toml";
  std::string single = hh::read_text_file(bench);
  single = single.substr(0, single.find("[[step]]")) + R"([[step]]
kind = "ambient_check"
every = 40
dwell_s = 3.0
[[step]]
kind = "sphere_sweep"
directions = 600
magnitude_uT = 50
)";
  const std::string cage = "../../cage/examples/sim.toml";
  single.replace(single.find(cage), cage.size(), std::string(HARNESS_SOURCE_DIR) + "/cage/examples/sim.toml");
  const auto interleaved = run_and_analyse(bench, "realistic", 4, dir.path() + "/interleaved");
  const auto one_sweep = run_and_analyse(dir.write("single.toml", single), "realistic", 4, dir.path() + "/single");
  for (const auto* run : {&interleaved, &one_sweep}) {
    const analysis::SensorAnalysis* mmc = nullptr;
    for (const auto& s : run->sensors)
      if (s.name == "mmc5983") mmc = &s;
    REQUIRE(mmc);
    const auto& t = mmc->diagnostics.temperature;
    INFO((run == &interleaved ? "interleaved: " : "one sweep: ") << t.reason);
    CHECK(t.spread_C > 2.5);
    if (run == &interleaved) {
      CHECK(t.estimated);
      CHECK(t.direction_r2 < analysis::kMaxTempcoDirectionR2);
      REQUIRE(t.truth_scale_per_C);
      CHECK(t.offset_uT_per_C);
    } else {
      CHECK_FALSE(t.estimated);
      CHECK(t.direction_r2 > analysis::kMaxTempcoDirectionR2);
      CHECK_THAT(t.reason, Catch::Matchers::Contains("ties the field's direction to time"));
    }
  }
}
