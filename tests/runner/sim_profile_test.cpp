// SPDX-License-Identifier: MIT
// The simulation profiles: ideal is the built-in defaults, every profile parses, the default of --sim is
// realistic, the profile is recorded in run_meta, and a realistic campaign fills samples.temperature_C.
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>

#include "common/errors.hpp"
#include "common/file_text.hpp"
#include "common/sha256.hpp"
#include "run_process.hpp"
#include "runner/campaign_runner.hpp"
#include "runner/campaign_sim_config.hpp"
#include "store/run_store.hpp"

using namespace hh;
using Catch::Matchers::Contains;
using hh::test::TempDir;

namespace {
std::string source_text(const std::string& relative) {
  return hh::read_text_file(std::string(HARNESS_SOURCE_DIR) + "/" + relative);
}
}  // namespace

TEST_CASE("the ideal profile is the built-in simulation, value for value", "[runner][sim]") {
  const runner::CampaignSimConfig ideal = runner::load_sim_profile("ideal");
  const runner::CampaignSimConfig built_in;
  const auto& a = ideal.cage;
  const auto& b = built_in.cage;
  CHECK(a.coil_matrix_error_relative == b.coil_matrix_error_relative);
  CHECK(a.ambient_offset_uT == b.ambient_offset_uT);
  CHECK(a.ambient_drift_amplitude_uT == b.ambient_drift_amplitude_uT);
  CHECK(a.ambient_drift_period_s == b.ambient_drift_period_s);
  CHECK(a.supply_gain_error_relative == b.supply_gain_error_relative);
  CHECK(a.supply_offset_error_A == b.supply_offset_error_A);
  CHECK(a.coil_resistance_error_relative == b.coil_resistance_error_relative);
  CHECK(a.coil_inductance_H == b.coil_inductance_H);
  CHECK(a.readback_noise_counts == b.readback_noise_counts);
  CHECK(a.reference_noise_uT == b.reference_noise_uT);
  CHECK_FALSE(a.geometry);
  CHECK(a.ambient_sigma_uT == 0);
  const auto& ra = *ideal.sensors.rm3100;
  const auto& rb = *built_in.sensors.rm3100;
  CHECK(ra.mounting.sensor_from_cage == rb.mounting.sensor_from_cage);
  CHECK(ra.mounting.soft_iron == rb.mounting.soft_iron);
  CHECK(ra.mounting.hard_iron_uT == rb.mounting.hard_iron_uT);
  CHECK(ra.noise_nT_at_cc200 == rb.noise_nT_at_cc200);
  CHECK_FALSE(ra.population.any());
  const auto& ma = *ideal.sensors.mmc5983;
  const auto& mb = *built_in.sensors.mmc5983;
  CHECK(ma.mounting.sensor_from_cage == mb.mounting.sensor_from_cage);
  CHECK(ma.mounting.soft_iron == mb.mounting.soft_iron);
  CHECK(ma.mounting.hard_iron_uT == mb.mounting.hard_iron_uT);
  CHECK(ma.noise_nT_at_100Hz == mb.noise_nT_at_100Hz);
  CHECK(ma.bridge_offset_counts == mb.bridge_offset_counts);
  CHECK(ma.offset_tempco_counts_per_C == mb.offset_tempco_counts_per_C);
  CHECK(ma.temperature_C == mb.temperature_C);
  CHECK(ma.temperature_drift_C_per_h == mb.temperature_drift_C_per_h);
  CHECK(ma.hysteresis_threshold_uT == 0);
  CHECK_FALSE(ma.population.any());
}

TEST_CASE("every profile parses, the compiled-in text is the file's", "[runner][sim]") {
  for (const auto& p : runner::sim_profiles()) {
    const runner::CampaignSimConfig c = runner::load_sim_profile(p.name);
    CHECK(c.profile == p.name);
    CHECK(c.text == source_text("scenarios/sim/" + std::string(p.name) + ".toml"));
  }
  CHECK(runner::choose_campaign_sim_config(std::nullopt, std::nullopt).profile == "realistic");
  CHECK_THROWS_WITH(runner::load_sim_profile("gentle"), Contains("no such simulation profile") && Contains("harsh"));
  CHECK_THROWS_AS(runner::choose_campaign_sim_config(std::filesystem::path("x.toml"), std::string("ideal")),
                  InputError);
  const auto realistic = runner::load_sim_profile("realistic");
  CHECK(realistic.cage.geometry);
  CHECK(realistic.sensors.rm3100->population.any());
  CHECK(realistic.sensors.mmc5983->population.any());
  CHECK(realistic.sensors.rm3100->imperfections.position_m != realistic.sensors.mmc5983->imperfections.position_m);
}

TEST_CASE("realistic draws different chips per seed, within the stated spread", "[runner][sim]") {
  const auto realistic = runner::load_sim_profile("realistic");
  std::vector<Eigen::Matrix3d> k;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    sensors::sim::SensorSimConfig c = realistic.sensors;
    sensors::sim::apply_seed(c, seed);
    const auto& m = c.mmc5983->mounting;
    k.push_back(m.soft_iron * m.sensor_from_cage);
    const auto& spread = c.mmc5983->population;
    for (int a = 0; a < 3; ++a) {
      CHECK(std::abs(m.hard_iron_uT(a)) < 5 * spread.hard_iron_sigma_uT(a));
      CHECK(std::abs(m.soft_iron(a, a) - 1) < 5 * spread.sensitivity_sigma_relative + 5 * spread.cross_axis_sigma);
    }
  }
  for (std::size_t i = 1; i < k.size(); ++i) CHECK((k[i] - k[i - 1]).norm() > 1e-3);
}

TEST_CASE("a --sim campaign records its profile and fills the MMC5983MA temperature", "[runner][sim]") {
  TempDir dir;
  runner::RunRequest r;
  r.scenario_file = dir.write("s.toml", R"(
[campaign]
name = "t"
sample_rate_Hz = 20
[campaign.defaults]
settle_s = 0.2
dwell_s = 0.2
[campaign.sensors.rm3100]
[campaign.sensors.mmc5983]
set_reset = true
[[step]]
kind = "setpoints"
fields_uT = [[10, 0, 0], [0, -20, 5], [30, 10, -10]]
)");
  r.sim = true;  // no profile: realistic
  r.out_dir = dir.path() + "/run";
  r.progress = false;
  const runner::RunOutcome o = runner::run_campaign(r);
  REQUIRE(o.status() == hh::store::RunStatus::complete);
  const store::RunStore s = store::RunStore::open(dir.path() + "/run");
  CHECK(s.meta("sim_profile") == "realistic");
  CHECK(s.meta("sim_profile_sha256") == sha256_hex(source_text("scenarios/sim/realistic.toml")));
  const auto mmc = s.samples(hh::SensorKind::mmc5983);
  REQUIRE_FALSE(mmc.empty());
  for (const auto& sample : mmc) {
    REQUIRE(sample.temperature_C);
    CHECK(*sample.temperature_C == Approx(23.5).margin(1.0));  // the profile's board, 0.78 °C steps
  }
  for (const auto& sample : s.samples(hh::SensorKind::rm3100)) CHECK_FALSE(sample.temperature_C);
}
