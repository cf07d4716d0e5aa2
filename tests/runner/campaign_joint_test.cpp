// SPDX-License-Identifier: MIT
// The joint model in a campaign with a scalar reference (issue 23): the cage measured together with the sensors,
// and the configured cage judged against the fit's own σ. A cage file whose statement is tight and whose matrix
// is 0.1 % off in one coil constant, or 0.1° off in one axis angle, fails and names the axis or the pair; the
// honest one passes. In-process, against the realistic simulation.
#include <algorithm>
#include <cmath>
#include <numbers>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "analysis/analyse.hpp"
#include "example_inputs.hpp"
#include "reports/results_json.hpp"
#include "reports/uncertainty_section.hpp"
#include "run_process.hpp"
#include "runner/campaign_runner.hpp"
#include "store/run_store.hpp"
#include "store/vocabulary.hpp"

using namespace hh;
using Catch::Matchers::Contains;
using hh::test::example_cage_stating;
using hh::test::realistic_with_truth_scale;
using hh::test::TempDir;

namespace {

// The example cage stating its matrix to 0.01 % (what a characterisation against a reference reaches).
std::string tight_cage() {
  return example_cage_stating(R"([uncertainty]
matrix_relative_sigma = 1e-4
ambient_sigma_uT = [0.3, 0.3, 0.3]
current_gain_sigma_relative = 5e-5
current_offset_sigma_A = 0.0
current_polarity_offset_sigma_A = 5e-4
source = "test: characterised to 0.01 %"

)");
}

std::string scenario(const std::string& cage) {
  return fmt::format(R"([campaign]
name = "joint"
cage = "{}"
sample_rate_Hz = 10
[campaign.defaults]
settle_s = 0.3
dwell_s = 1.0
[campaign.sensors.rm3100]
[campaign.sensors.mmc5983]
[campaign.reference]
connection = "sim?noise_nT=0.1"
readings = 2
[campaign.thresholds.rm3100]
model = "joint"
vector_rms_uT = 0.2
[[step]]
kind = "ambient_check"
every = 50
dwell_s = 2.0
[[step]]
kind = "null"
[[step]]
kind = "sphere_sweep"
directions = 150
magnitude_uT = 50
[[step]]
kind = "magnitude_steps"
direction = [1, 1, 1]
magnitudes_uT = [10, 30, 60, 90]
)",
                     cage);
}

analysis::RunAnalysis run(const TempDir& dir, const std::string& name, const std::string& truth_scale,
                          std::uint64_t seed) {
  runner::RunRequest r;
  r.scenario_file = dir.write(name + ".toml", scenario(dir.write(name + "-cage.toml", tight_cage())));
  r.sim = true;
  r.sim_config = dir.write(name + "-sim.toml", realistic_with_truth_scale(truth_scale));
  r.seed = seed;
  r.out_dir = dir.path() + "/" + name;
  r.progress = false;
  const runner::RunOutcome outcome = runner::run_campaign(r);
  REQUIRE(outcome.status() == store::RunStatus::complete);
  return analysis::analyse(store::RunStore::open(*r.out_dir));
}

const nlohmann::json& consistency(const nlohmann::json& results) { return results.at("cage").at("consistency"); }

}  // namespace

TEST_CASE("the joint model: an honest cage passes, one 0.1 % off in one coil constant fails naming the axis",
          "[runner][joint]") {
  TempDir dir;
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    INFO("seed " << seed);
    const analysis::RunAnalysis analysed = run(dir, fmt::format("honest{}", seed), "1.0", seed);
    const nlohmann::json honest = reports::results_json(analysed);
    CHECK(consistency(honest).at("method") == "joint");
    CHECK(consistency(honest).at("consistent").get<bool>());
    // The claim is the joint model's, traceable to the reference, and the thresholds judge it.
    const nlohmann::json& rm = honest.at("sensors").at("rm3100");
    CHECK(rm.at("accuracy_claim_model") == "joint");
    CHECK_THAT(rm.at("accuracy").at("joint").at("basis").get<std::string>(),
               Contains("cage and sensors fitted together"));
    CHECK(rm.at("verdict") == "pass");
    // The cage as measured, against the simulator's true one: within 4σ of the fit.
    const nlohmann::json& j = honest.at("cage").at("joint");
    const nlohmann::json& t = honest.at("cage").at("sim_truth");
    for (int k = 0; k < 3; ++k) {
      CHECK(std::abs(j.at("coil_constant_error_ppm")[k].get<double>() -
                     t.at("coil_constant_error_ppm")[k].get<double>()) <
            4 * j.at("coil_constant_sigma_ppm")[k].get<double>());
      CHECK(std::abs(j.at("orthogonality_error_arcsec")[k].get<double>() -
                     t.at("orthogonality_error_arcsec")[k].get<double>()) <
            4 * j.at("orthogonality_sigma_arcsec")[k].get<double>());
      CHECK(j.at("coil_constant_sigma_ppm")[k].get<double>() < 100);  // the reference pins the cage
    }
    // Intrinsic parameters against the chip's truth.
    const nlohmann::json& cal = rm.at("calibration").at("joint");
    for (const auto& [value, sigma] : {std::pair{"scale_error_ppm", "scale_sigma_ppm"},
                                       std::pair{"nonorthogonality_arcsec", "nonorthogonality_sigma_arcsec"},
                                       std::pair{"offset_nT", "offset_sigma_nT"}})
      for (int k = 0; k < 3; ++k)
        CHECK(std::abs(cal.at("intrinsic").at(value)[k].get<double>() -
                       cal.at("sim_truth").at("intrinsic").at(value)[k].get<double>()) <
              5 * cal.at("intrinsic").at(sigma)[k].get<double>());
    // Most hold-out readings within the claim of the true field (the figure over many seeds: docs/figures.md).
    CHECK(rm.at("scores_true").at("joint").at("within_U95").get<double>() > 0.85);
    // A sensor whose dwell means' noise is not white on some axis is warned of, naming the component; the
    // others are not.
    for (const char* sensor : {"rm3100", "mmc5983"}) {
      INFO(sensor);
      std::string dominant;
      for (const auto& n : honest.at("sensors").at(sensor).at("calibration").at("joint").at("noise"))
        if (n.at("dominant") != "white") dominant = n.at("dominant").get<std::string>();
      std::string warning;
      for (const auto& w : honest.at("warnings"))
        if (w.get<std::string>().rfind(std::string(sensor) + ": noise:", 0) == 0) warning = w.get<std::string>();
      if (dominant.empty())
        CHECK(warning.empty());
      else
        CHECK_THAT(warning, Contains("(component " + dominant + ")"));
    }
    // The budget table of the joint model shows the shares of each line and the largest.
    const std::string html =
        reports::uncertainty_section(*std::find_if(analysed.sensors.begin(), analysed.sensors.end(),
                                                   [](const auto& s) { return s.name == "rm3100"; }),
                                     analysed);
    const std::size_t table = html.find("<h4>joint</h4>");
    REQUIRE(table != std::string::npos);
    CHECK(html.find("Largest share of the variance", table) != std::string::npos);
  }
  const nlohmann::json off = reports::results_json(run(dir, "off", "[1.001, 1.0, 1.0]", 3));
  const nlohmann::json& k = consistency(off);
  CHECK_FALSE(k.at("consistent").get<bool>());
  REQUIRE(k.at("findings").size() >= 1);
  CHECK_THAT(k.at("findings")[0].get<std::string>(), Contains("the x coil constant is +"));
  // The finding is the cage's own departure (the statement's draw, then 0.1 %), measured to the fit's σ.
  const nlohmann::json& truth = off.at("cage").at("sim_truth").at("coil_constant_error_ppm");
  CHECK(truth[0].get<double>() > 500);
  CHECK(k.at("coil_constant_error_ppm")[0].get<double>() ==
        Approx(truth[0].get<double>())
            .margin(4 * off.at("cage").at("joint").at("coil_constant_sigma_ppm")[0].get<double>()));
  CHECK(off.at("sensors").at("rm3100").at("verdict") == "fail");
}

TEST_CASE("the joint model: a cage file 0.1° off in one axis angle fails naming the pair", "[runner][joint]") {
  TempDir dir;
  analysis::RunAnalysis honest = run(dir, "tilted", "1.0", 4);
  CHECK(honest.reference->consistency->consistent);
  // The same run judged against a cage file whose x axis is turned 0.1° towards y: the (x, y) angle is off.
  analysis::RunRecord record = honest.record;
  std::string& text = record.meta.at(std::string(store::meta_key::cage_text));
  const double t = 0.1 * std::numbers::pi / 180;
  const auto replace = [&](const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    REQUIRE(at != std::string::npos);
    text.replace(at, from.size(), to);
  };
  replace("[47.60, 0.35, -0.22]", fmt::format("[{:.6f}, 0.35, -0.22]", 47.60 * std::cos(t) - 0.28 * std::sin(t)));
  replace("[0.28, 48.90, 0.41]", fmt::format("[{:.6f}, 48.90, 0.41]", 47.60 * std::sin(t) + 0.28 * std::cos(t)));
  const nlohmann::json r = reports::results_json(analysis::analyse(std::move(record)));
  const nlohmann::json& k = consistency(r);
  CHECK_FALSE(k.at("consistent").get<bool>());
  REQUIRE(k.at("findings").size() >= 1);
  CHECK_THAT(k.at("findings")[0].get<std::string>(), Contains("the angle of the coil pair (x, y)"));
  CHECK(std::abs(k.at("orthogonality_error_arcsec")[0].get<double>()) > 300);
}
