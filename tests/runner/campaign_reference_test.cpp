// SPDX-License-Identifier: MIT
// A scalar reference in a campaign ([campaign.reference]): its |B| recorded per set point, the configured cage
// judged against it, and a mis-characterised cage failing every sensor. In-process, against the realistic
// simulation, whose true coil matrix is drawn from the cage file's own [uncertainty] statement.
#include <cmath>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "analysis/analyse.hpp"
#include "cage/scalar_characterization.hpp"
#include "common/errors.hpp"
#include "reports/html_report.hpp"
#include "reports/results_json.hpp"
#include "run_process.hpp"
#include "runner/campaign_runner.hpp"
#include "runner/rig.hpp"
#include "store/run_store.hpp"

using namespace hh;
using Catch::Matchers::Contains;
using hh::test::TempDir;

namespace {

std::string source_file(const std::string& relative) {
  std::ifstream in(std::string(HARNESS_SOURCE_DIR) + "/" + relative);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The example cage with its [uncertainty] replaced: the coil matrix stated to 0.05 % (relative, per element).
std::string cage_stating(const std::string& uncertainty) {
  std::string text = source_file("cage/examples/sim.toml");
  const auto from = text.find("[uncertainty]");
  const auto to = text.find("[limits]");
  REQUIRE(from != std::string::npos);
  REQUIRE(to != std::string::npos);
  return text.substr(0, from) + uncertainty + "\n" + text.substr(to);
}
const std::string kStated005 = R"([uncertainty]
matrix_relative_sigma = 0.0005
ambient_sigma_uT = [0.3, 0.3, 0.3]
current_gain_sigma_relative = 2e-4
current_offset_sigma_A = 7e-4
source = "test: 0.05 % per element"
)";

// The realistic profile, its true coil constants scaled by `scale` (1: the statement is honest).
std::string realistic_scaled(double scale) {
  std::string text = source_file("scenarios/sim/realistic.toml");
  const auto at = text.find("[cage]\n");
  REQUIRE(at != std::string::npos);
  return text.insert(at + 7, fmt::format("truth_scale = {}\n", scale));
}

std::string scenario(const std::string& cage, const std::string& reference) {
  return fmt::format(R"([campaign]
name = "ref"
cage = "{}"
sample_rate_Hz = 10
[campaign.defaults]
settle_s = 0.3
dwell_s = 0.5
[campaign.sensors.rm3100]
[campaign.sensors.mmc5983]
[campaign.thresholds.rm3100]
vector_rms_uT = 1.0
{}
[[step]]
kind = "ambient_check"
every = 40
dwell_s = 1.0
[[step]]
kind = "null"
[[step]]
kind = "sphere_sweep"
directions = 60
magnitude_uT = 40
[[step]]
kind = "magnitude_steps"
direction = [1, 1, 1]
magnitudes_uT = [10, 30, 60, 90]
[[step]]
kind = "axis_sweeps"
magnitudes_uT = [25, 50]
)",
                     cage, reference);
}
const std::string kReference = "[campaign.reference]\nconnection = \"sim?noise_nT=0.05\"\nreadings = 2\n";

struct Campaign {
  runner::RunOutcome outcome;
  nlohmann::json results;
  analysis::RunAnalysis analysis;
};

Campaign run(const TempDir& dir, const std::string& name, const std::string& cage_text, double truth_scale,
             std::uint64_t seed, const std::string& reference = kReference) {
  runner::RunRequest r;
  const std::string cage = dir.write(name + "-cage.toml", cage_text);
  r.scenario_file = dir.write(name + ".toml", scenario(cage, reference));
  r.sim = true;
  r.sim_config = dir.write(name + "-sim.toml", realistic_scaled(truth_scale));
  r.seed = seed;
  r.out_dir = dir.path() + "/" + name;
  r.progress = false;
  Campaign c;
  c.outcome = runner::run_campaign(r);
  c.analysis = analysis::analyse(store::RunStore::open(*r.out_dir));
  c.results = reports::results_json(c.analysis);
  return c;
}

// Reads the true |B| like the simulated instrument, and fails on its `fail_at`-th reading.
class FailingReference final : public sensors::ScalarReference {
 public:
  // `unexpected`: an error that is neither the hardware's nor the input's (a bug, memory exhausted).
  FailingReference(std::function<Eigen::Vector3d()> field, int fail_at, bool unexpected = false)
      : field_(std::move(field)), fail_at_(fail_at), unexpected_(unexpected) {}
  [[nodiscard]] std::string name() const override { return "failing reference"; }
  [[nodiscard]] double read_magnitude_uT() override {
    if (++reads_ >= fail_at_ && unexpected_) throw std::length_error("vector::_M_realloc_insert");
    if (reads_ >= fail_at_) throw HardwareError("/dev/ttyUSB9: no complete line within 3 s");
    return field_().norm();
  }
  [[nodiscard]] double stated_sigma_uT() const override { return 1e-4; }

 private:
  std::function<Eigen::Vector3d()> field_;
  int fail_at_, reads_ = 0;
  bool unexpected_;
};

}  // namespace

TEST_CASE("a cage 0.5 % off a configuration that states 0.05 % fails every sensor, naming the cage", "[runner]") {
  TempDir dir;
  const Campaign c = run(dir, "off", cage_stating(kStated005), 1.005, 1);
  REQUIRE(c.outcome.status() == store::RunStatus::complete);
  const nlohmann::json& k = c.results.at("cage").at("consistency");
  CHECK_FALSE(k.at("consistent").get<bool>());
  CHECK(k.at("chi2_p").get<double>() < 1e-6);
  // The implied coil constants and angles are the simulated cage's own (drawn 0.05 % about the configuration,
  // then scaled by 1.005), within the check's σ.
  const store::CageTruth& truth = *c.analysis.record.truth.cage;
  const cage::CoilGeometry real = cage::coil_geometry(truth.coil_matrix_uT_per_A);
  const cage::CoilGeometry configured = cage::coil_geometry(*truth.configured_coil_matrix_uT_per_A);
  for (int i = 0; i < 3; ++i) {
    const double true_ppm = 1e6 * (real.coil_constant_uT_per_A(i) / configured.coil_constant_uT_per_A(i) - 1);
    const double true_arcsec = (real.orthogonality_rad(i) - configured.orthogonality_rad(i)) * 180 / M_PI * 3600;
    CHECK(true_ppm > 3000);
    CHECK(k.at("coil_constant_error_ppm")[i].get<double>() ==
          Approx(true_ppm).margin(3 * k.at("coil_constant_sigma_ppm")[i].get<double>()));
    CHECK(k.at("orthogonality_error_arcsec")[i].get<double>() ==
          Approx(true_arcsec).margin(3 * k.at("orthogonality_sigma_arcsec")[i].get<double>()));
  }
  CHECK(c.results.at("run").at("verdict") == "fail");
  for (const auto& [name, sensor] : c.results.at("sensors").items()) {
    INFO(name);
    bool found = false;
    for (const auto& check : sensor.at("checks"))
      if (check.at("name") == "cage_consistency") {
        found = true;
        CHECK_FALSE(check.at("pass").get<bool>());
        CHECK_THAT(check.at("detail").get<std::string>(), Contains("the cage 'sim-1m' is inconsistent"));
      }
    CHECK(found);
    CHECK(sensor.at("verdict") == "fail");
    CHECK_THAT(sensor.at("verdict_basis").get<std::string>(), Contains("Fails on the cage"));
    // The calibrated |B| against the reference shows the cage's error the commanded fields cannot: the scalar
    // fits hold the readings to the reference's |B|.
    CHECK(sensor.at("scores").at("reference").at("setpoints").get<int>() > 0);
  }
  // The commanded magnitudes are about 0.5 % off the reference's.
  CHECK(std::abs(c.results.at("cage").at("reference").at("commanded_minus_reference_mean_nT").get<double>()) > 50);
  // The reference enters the scalar fits' budgets.
  bool reference_line = false;
  for (const auto& line : c.results.at("sensors").at("rm3100").at("budget").at("known_magnitude"))
    reference_line = reference_line || line.at("source") == "reference";
  CHECK(reference_line);
  CHECK_THAT(c.results.at("sensors").at("rm3100").at("accuracy").at("known_magnitude").at("basis").get<std::string>(),
             Contains("Traceable to scalar reference"));
  const std::string html = reports::html_report(c.analysis);
  CHECK_THAT(html, Contains("<section id=\"cage-consistency\"><h2>Cage against the scalar reference</h2>") &&
                       Contains("<span class=\"fail\">inconsistent</span>") && Contains("the cage &#39;sim-1m&#39;"));
}

TEST_CASE("the same cage with its uncertainty stated honestly is consistent in most seeds", "[runner]") {
  TempDir dir;
  int consistent = 0;
  std::vector<double> p;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const Campaign c = run(dir, fmt::format("honest{}", seed), cage_stating(kStated005), 1.0, seed);
    REQUIRE(c.outcome.status() == store::RunStatus::complete);
    const nlohmann::json& k = c.results.at("cage").at("consistency");
    p.push_back(k.at("chi2_p").get<double>());
    consistent += k.at("consistent").get<bool>();
  }
  INFO(fmt::format("chi2 p over seeds 1..6: {}", fmt::join(p, ", ")));
  CHECK(consistent == 6);
}

TEST_CASE("without a reference the accuracy is relative to the configured cage and no cage check is made",
          "[runner]") {
  TempDir dir;
  std::string text = source_file("cage/examples/sim.toml");
  text = text.substr(0, text.find("[uncertainty]")) + text.substr(text.find("[limits]"));
  const Campaign c = run(dir, "plain", text, 1.005, 2, "");
  REQUIRE(c.outcome.status() == store::RunStatus::complete);
  CHECK(c.results.at("cage").at("consistency").is_null());
  const nlohmann::json& rm = c.results.at("sensors").at("rm3100");
  CHECK_THAT(rm.at("accuracy").at("vector").at("basis").get<std::string>(),
             Contains("Relative to the configured cage (no stated uncertainty)"));
  CHECK_THAT(rm.at("verdict_basis").get<std::string>(), Contains("Relative to the configured cage"));
  for (const auto& check : rm.at("checks")) CHECK(check.at("name") != "cage_consistency");
  // The cage's 0.5 % goes unseen: the vector calibration passes against the commanded fields.
  CHECK(rm.at("verdict") == "pass");
}

TEST_CASE("a reference that fails mid-run stops the run safely, keeps what was committed, and resumes", "[runner]") {
  TempDir dir;
  runner::RunRequest r;
  const std::string cage = dir.write("cage.toml", cage_stating(kStated005));
  r.scenario_file = dir.write("s.toml", scenario(cage, kReference));
  r.sim = true;
  r.out_dir = dir.path() + "/run";
  r.progress = false;
  r.make_reference = [](const sensors::ScalarReferenceSpec&, const std::function<Eigen::Vector3d()>& field) {
    // 2 readings per set point: fails in the 21st set point that is read (set point 1, the null step, is not).
    return std::make_unique<FailingReference>(field, 2 * 20 + 1);
  };
  double current_after = -1;
  r.observer.before_teardown = [&](runner::Rig& rig) {
    current_after = rig.simulated_coil_currents_A().cwiseAbs().maxCoeff();
  };
  const runner::RunOutcome o = runner::run_campaign(r);
  CHECK(o.end == runner::RunEnd::hardware_failure);
  CHECK(o.status() == store::RunStatus::failed);
  CHECK_THAT(o.reason, Contains("/dev/ttyUSB9: no complete line"));
  CHECK(current_after < 1e-6);
  {
    const store::RunStore s = store::RunStore::open(*r.out_dir);
    CHECK(s.committed_setpoints() == 21);
    const auto readings = s.reference_readings();
    CHECK(readings.size() == 20);
    CHECK_FALSE(readings.count(1));  // the null step: below min_field_uT
    for (const auto& [index, reading] : readings) {
      CHECK(reading.readings == 2);
      CHECK(reading.magnitude_uT > 0);
      CHECK(reading.sigma_uT > 0);
    }
  }
  runner::RunRequest resume;
  resume.resume = *r.out_dir;
  resume.progress = false;
  const runner::RunOutcome done = runner::run_campaign(resume);
  REQUIRE(done.status() == store::RunStatus::complete);
  const store::RunStore s = store::RunStore::open(*r.out_dir);
  std::size_t strong = 0;  // set points at 10 µT or more: every one has its reading
  for (const auto& p : s.setpoints())
    strong += Eigen::Vector3d(p.commanded_uT[0], p.commanded_uT[1], p.commanded_uT[2]).norm() >= 10;
  CHECK(s.reference_readings().size() == strong);
  CHECK(s.meta("reference_connection") == "sim?noise_nT=0.05");
}

TEST_CASE("an unexpected error mid-run still ends the run through the safe stop, recorded failed with its event",
          "[runner][lost-output]") {
  // Issue 24: an exception of no kind the runner knew (there: fmt's system_error from a closed stderr) unwound
  // past close_campaign: no safe-stop event, the run left `running`.
  TempDir dir;
  runner::RunRequest r;
  r.scenario_file = dir.write("s.toml", scenario(dir.write("cage.toml", cage_stating(kStated005)), kReference));
  r.sim = true;
  r.out_dir = dir.path() + "/run";
  r.progress = false;
  r.make_reference = [](const sensors::ScalarReferenceSpec&, const std::function<Eigen::Vector3d()>& field) {
    return std::make_unique<FailingReference>(field, 2 * 5 + 1, true);
  };
  double current_after = -1;
  r.observer.before_teardown = [&](runner::Rig& rig) {
    current_after = rig.simulated_coil_currents_A().cwiseAbs().maxCoeff();
  };
  const runner::RunOutcome o = runner::run_campaign(r);
  CHECK(o.status() == store::RunStatus::failed);
  CHECK(o.end == runner::RunEnd::unexpected_failure);
  CHECK_THAT(o.reason, Contains("_M_realloc_insert"));
  CHECK(current_after < 1e-6);
  const store::RunStore s = store::RunStore::open(*r.out_dir);
  CHECK(s.meta("status") == "failed");
  CHECK(s.committed_setpoints() == 6);
  bool failed_event = false, safe_stop = false;
  for (const auto& e : s.events()) {
    failed_event = failed_event || (e.source == "runner" && e.message == "run failed: vector::_M_realloc_insert");
    safe_stop = safe_stop || (e.source == "cage:cage" && e.message.find("safe stop (run failed): outputs off, "
                                                                        "relays open") != std::string::npos);
  }
  CHECK(failed_event);
  CHECK(safe_stop);
}

TEST_CASE("a malformed [campaign.reference] is refused before anything exists, naming file, line and key",
          "[runner]") {
  TempDir dir;
  runner::RunRequest r;
  r.sim = true;
  r.out_dir = dir.path() + "/run";
  r.progress = false;
  const std::string cage = dir.write("cage.toml", cage_stating(kStated005));
  r.scenario_file =
      dir.write("a.toml", scenario(cage, "[campaign.reference]\nconnection = \"serial:/dev/ttyUSB1?baud=12345\"\n"));
  CHECK_THROWS_WITH(runner::run_campaign(r),
                    Contains("a.toml:13: key 'campaign.reference.connection'") && Contains("baud=12345"));
  r.scenario_file = dir.write("b.toml", scenario(cage, "[campaign.reference]\nconnection = \"sim\"\nreading = 3\n"));
  CHECK_THROWS_WITH(runner::run_campaign(r), Contains("b.toml:14") && Contains("campaign.reference.reading"));
  r.scenario_file = dir.write("c.toml", scenario(cage, "[campaign.reference]\nconnection = \"sim\"\nreadings = 0\n"));
  CHECK_THROWS_WITH(runner::run_campaign(r), Contains("c.toml:14") && Contains("campaign.reference.readings"));
  // A simulated instrument in the lab.
  r.sim = false;
  r.scenario_file = dir.write("d.toml", scenario(cage, "[campaign.reference]\nconnection = \"sim?noise_nT=1\"\n"));
  CHECK_THROWS_WITH(runner::run_campaign(r), Contains("d.toml:13") && Contains("needs --sim"));
  CHECK_FALSE(std::filesystem::exists(dir.path() + "/run"));
}
