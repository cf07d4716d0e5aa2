// SPDX-License-Identifier: MIT
// The simulation config sections: every key, defaults, refusal of unknown keys and bad values with
// file:line, embedding next to other components' sections, seeds, and the standalone field sources.
#include "sensors/sim/sim_config.hpp"

#include <cmath>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "common/errors.hpp"

using namespace hh;
using namespace hh::sensors::sim;

namespace {
SensorSimConfig parse(const std::string& text) {
  return parse_sensor_sim_config(TomlDocument::parse(text, "sim.toml").root());
}
}  // namespace

TEST_CASE("Sim config: defaults resemble real chips", "[sim-config]") {
  const SensorSimConfig c = parse("");
  REQUIRE(c.rm3100);
  REQUIRE(c.mmc5983);
  CHECK(c.rm3100->address == 0x20);
  CHECK(c.rm3100->noise_nT_at_cc200 == 15.0);
  CHECK(c.rm3100->saturation_uT == 800.0);
  CHECK_FALSE(c.rm3100->mounting.soft_iron.isIdentity());
  CHECK(c.rm3100->mounting.hard_iron_uT.norm() > 1.0);
  CHECK(c.mmc5983->noise_nT_at_100Hz == 40.0);
  CHECK(c.mmc5983->bridge_offset_counts.norm() > 0);
  CHECK(c.mcp2221.report_round_trip_s == 1e-3);
  CHECK(c.field.mode == FieldConfig::Mode::rotating);
}

TEST_CASE("Sim config: every key", "[sim-config]") {
  const SensorSimConfig c = parse(R"(
[mcp2221]
report_round_trip_s = 0.002
serial_number = "LAB42"
fault = "unplugged"
fault_after_s = 3.5

[rm3100]
address = 0x22
seed = 99
mounting_rpy_deg = [0.0, 0.0, 90.0]
soft_iron = [[1.0, 0.01, 0.0], [0.01, 1.0, 0.0], [0.0, 0.0, 1.0]]
hard_iron_uT = [1.0, 2.0, 3.0]
noise_nT_at_cc200 = 20
saturation_uT = 700
fault = "bist_fail"
fault_after_s = 1

[mmc5983]
seed = 7
noise_nT_at_100Hz = 50.5
bridge_offset_counts = [10, 20, 30]
offset_tempco_counts_per_C = [1, 2, 3]
temperature_C = 30
temperature_drift_C_per_h = -2
fault = "frozen"

[field]
mode = "fixed"
fixed_uT = [1, 2, 3]
magnitude_uT = 40
period_s = 60
turns = 5
)");
  CHECK(c.mcp2221.report_round_trip_s == 0.002);
  CHECK(c.mcp2221.serial_number == "LAB42");
  CHECK(c.mcp2221.unplug_at_s == 3.5);
  CHECK(c.rm3100->address == 0x22);
  CHECK(c.rm3100->seed == 99);
  // Yaw 90°: the sensor's x axis points along the cage's y.
  CHECK((c.rm3100->mounting.sensor_from_cage * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitX()));
  CHECK(c.rm3100->mounting.soft_iron(0, 1) == 0.01);
  CHECK(c.rm3100->mounting.hard_iron_uT == Eigen::Vector3d(1, 2, 3));
  CHECK(c.rm3100->noise_nT_at_cc200 == 20);
  CHECK(c.rm3100->saturation_uT == 700);
  CHECK(c.rm3100->fault.fault == ChipFault::bist_fail);
  CHECK(c.rm3100->fault.from_s == 1);
  CHECK(c.mmc5983->seed == 7);
  CHECK(c.mmc5983->noise_nT_at_100Hz == 50.5);
  CHECK(c.mmc5983->bridge_offset_counts == Eigen::Vector3d(10, 20, 30));
  CHECK(c.mmc5983->offset_tempco_counts_per_C == Eigen::Vector3d(1, 2, 3));
  CHECK(c.mmc5983->temperature_C == 30);
  CHECK(c.mmc5983->temperature_drift_C_per_h == -2);
  CHECK(c.mmc5983->fault.fault == ChipFault::frozen);
  CHECK(c.field.mode == FieldConfig::Mode::fixed);
  CHECK(c.field.fixed_uT == Eigen::Vector3d(1, 2, 3));
  CHECK(c.field.period_s == 60);
}

TEST_CASE("Sim config: refusals name file, line and key", "[sim-config]") {
  CHECK_THROWS_WITH(parse("[rm3100]\nseed = 1\nnosie_nT_at_cc200 = 3\n"),
                    "sim.toml:3: unknown key 'rm3100.nosie_nT_at_cc200'");
  CHECK_THROWS_WITH(parse("[mmc5983]\nfault = \"bist_fail\"\n"),
                    Catch::Contains("sim.toml:2") && Catch::Contains("'bist_fail' is not one of"));
  CHECK_THROWS_WITH(parse("[rm3100]\nfault = \"temperature_stuck\"\n"),
                    Catch::Contains("sim.toml:2") && Catch::Contains("'temperature_stuck' is not one of"));
  CHECK(parse("[mmc5983]\nfault = \"temperature_stuck\"\n").mmc5983->fault.fault == ChipFault::temperature_stuck);
  CHECK_THROWS_WITH(parse("[rm3100]\naddress = 0x30\n"), Catch::Contains("sim.toml:2: key 'rm3100.address'"));
  CHECK_THROWS_WITH(parse("[rm3100]\nsoft_iron = [[1, 0, 0], [0, 1, 0]]\n"), Catch::Contains("3 rows"));
  CHECK_THROWS_WITH(parse("[rm3100]\nsoft_iron = [[0, 0, 0], [0, 1, 0], [0, 0, 1]]\n"),
                    Catch::Contains("determinant"));
  CHECK_THROWS_WITH(parse("[field]\nmode = \"spinning\"\n"), Catch::Contains("sim.toml:2"));
  CHECK_THROWS_WITH(parse("[field]\nperiod_s = 0\n"), Catch::Contains("must be > 0"));
  CHECK_THROWS_WITH(parse("[mcp2221]\nfault_after_s = -1\n"), Catch::Contains("must be >= 0"));
  CHECK_THROWS_AS(parse("[rm3100]\nhard_iron_uT = [1, 2]\n"), InputError);
}

TEST_CASE("Sim config: a chip can be left off the bus, other sections belong to others", "[sim-config]") {
  const auto doc = TomlDocument::parse("[cage]\nanything = 1\n[rm3100]\npresent = false\n", "sim.toml");
  const SensorSimConfig c = parse_sensor_sim_config(doc.root());
  CHECK_FALSE(c.rm3100);
  CHECK(c.mmc5983);
  // Each section parser works on its own, for a file the campaign assembles.
  const auto mmc = parse_mmc5983_section(TomlDocument::parse("seed = 5\n", "part.toml").root());
  CHECK(mmc->seed == 5);
}

TEST_CASE("Sim config: one run seed seeds both chips differently", "[sim-config]") {
  SensorSimConfig c = parse("");
  apply_seed(c, 10);
  CHECK(c.rm3100->seed == 21);
  CHECK(c.mmc5983->seed == 22);
}

TEST_CASE("Field sources", "[sim-config][field]") {
  const FieldSource fixed = make_field_source(parse("[field]\nmode = \"fixed\"\nfixed_uT = [1, 2, 3]\n").field);
  CHECK(fixed(0) == Eigen::Vector3d(1, 2, 3));
  CHECK(fixed(1e6) == Eigen::Vector3d(1, 2, 3));
  const FieldSource tumble = rotating_field(50.0, 100.0, 10.0);
  double z_min = 1, z_max = -1;
  int octants = 0;
  std::array<bool, 8> seen{};
  for (int i = 0; i < 10000; ++i) {
    const Eigen::Vector3d b = tumble(i * 0.01);
    CHECK(b.norm() == Approx(50.0));
    z_min = std::min(z_min, b.z() / 50);
    z_max = std::max(z_max, b.z() / 50);
    seen[static_cast<std::size_t>((b.x() > 0) + 2 * (b.y() > 0) + 4 * (b.z() > 0))] = true;
  }
  for (bool s : seen) octants += s;
  CHECK(z_max == Approx(1.0));
  CHECK(z_min == Approx(-1.0).margin(1e-3));
  CHECK(octants == 8);
  CHECK(tumble(0).isApprox(Eigen::Vector3d(0, 0, 50)));
  CHECK(tumble(50).isApprox(Eigen::Vector3d(0, 0, -50), 1e-9));
}

TEST_CASE("Truth records serialise", "[sim-config][truth]") {
  VirtualClock clock;
  Rm3100Model rm(clock, fixed_field({0, 0, 0}), default_rm3100_params());
  const nlohmann::json j = rm.truth();
  CHECK(j["sensor"] == "rm3100");
  CHECK(j["K"].size() == 3);
  CHECK(j["b_uT"][0].get<double>() == 3.2);
  CHECK(j["noise_uT_rms"][0].get<double>() == Approx(0.015));
  CHECK(j["fault"] == "none");
  Mmc5983Model mmc(clock, fixed_field({0, 0, 0}), default_mmc5983_params());
  const nlohmann::json k = mmc.truth();
  CHECK(k["bridge_offset_uT"][0].get<double>() == Approx(420 / 163.84));
  CHECK(k.contains("temperature_C"));
}

TEST_CASE("Sim config: [<chip>.shift] changes the chip's gains and hard iron; out of range refused",
          "[sim-config][shift]") {
  const SensorSimConfig c = parse("[rm3100.shift]\nscale_ppm = [200, 0, -50]\noffset_uT = [0.1, 0, 0]\n");
  CHECK(c.rm3100->imperfections.shift_scale_ppm.isApprox(Eigen::Vector3d(200, 0, -50)));
  CHECK(c.rm3100->imperfections.shift_offset_uT.isApprox(Eigen::Vector3d(0.1, 0, 0)));
  CHECK(c.mmc5983->imperfections.shift_scale_ppm.isZero());
  // The physics applies it to the configured chip: S's rows scaled, h moved; the truth records the changed chip.
  const auto& m = c.rm3100->mounting;
  const SensorPhysics shifted(m, fixed_field({10, 20, 30}), 1, c.rm3100->imperfections);
  const SensorPhysics plain(m, fixed_field({10, 20, 30}), 1, {});
  const ChipTruth ts = shifted.truth(SensorKind::rm3100, 0x20, 1, {}, {});
  const ChipTruth tp = plain.truth(SensorKind::rm3100, 0x20, 1, {}, {});
  CHECK(ts.soft_iron.row(0).isApprox(tp.soft_iron.row(0) * (1 + 200e-6), 1e-15));
  CHECK(ts.soft_iron.row(1).isApprox(tp.soft_iron.row(1), 1e-15));
  CHECK(ts.soft_iron.row(2).isApprox(tp.soft_iron.row(2) * (1 - 50e-6), 1e-15));
  CHECK((ts.hard_iron_uT - tp.hard_iron_uT).isApprox(Eigen::Vector3d(0.1, 0, 0)));
  CHECK_THROWS_WITH(parse("[rm3100.shift]\nscale_ppm = [2e5, 0, 0]\n"), Catch::Contains("scale_ppm"));
  CHECK_THROWS_WITH(parse("[mmc5983.shift]\noffset_uT = [0, 0, 5000]\n"), Catch::Contains("offset_uT"));
  CHECK_THROWS_WITH(parse("[rm3100.shift]\nscale = [1, 0, 0]\n"), Catch::Contains("scale"));
}

TEST_CASE("Sim config: a population's own seed draws the same chip whatever --seed", "[sim-config][shift]") {
  SensorSimConfig base = parse("[rm3100.population]\nsensitivity_sigma_relative = 0.02\nseed = 5\n");
  REQUIRE(base.rm3100->population.seed);
  SensorSimConfig a = base, b = base, unseeded = parse("[rm3100.population]\nsensitivity_sigma_relative = 0.02\n");
  SensorSimConfig unseeded_b = unseeded;
  apply_seed(a, 1);
  apply_seed(b, 2);
  apply_seed(unseeded, 1);
  apply_seed(unseeded_b, 2);
  CHECK(a.rm3100->mounting.soft_iron == b.rm3100->mounting.soft_iron);
  CHECK(a.rm3100->seed != b.rm3100->seed);  // the noise still follows --seed
  CHECK(unseeded.rm3100->mounting.soft_iron != unseeded_b.rm3100->mounting.soft_iron);
}
