// SPDX-License-Identifier: MIT
#include "sensors/sim/disturbance_sources.hpp"

#include <cmath>
#include <numbers>

#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include "common/errors.hpp"
#include "common/toml_config.hpp"
#include "sensors/mmc5983_driver.hpp"
#include "sensors/rm3100_driver.hpp"
#include "sensors/sim/sim_bench.hpp"
#include "sensors/sim/sim_config.hpp"
#include "test_support.hpp"

using namespace hh::sensors::sim;

namespace {

DisturbanceSource rod() {
  DisturbanceSource s;
  s.kind = DisturbanceKind::torquer_rod;
  s.position_m = Eigen::Vector3d(0.01, 0.02, -0.03);
  s.axis = Eigen::Vector3d(0, 0, 2);  // normalised on use
  s.turns = 500;
  s.core_area_m2 = 7.85e-5;  // a 10 mm core
  s.effective_permeability = 50;
  return s;
}

}  // namespace

TEST_CASE("torquer rod: N·i·A·μ_eff in the linear range, tanh saturation, remanence while off",
          "[sensors][sim][disturbance]") {
  DisturbanceSource r = rod();
  CHECK(rod_moment_per_A(r) == Approx(500 * 7.85e-5 * 50));
  CHECK(rod_moment_Am2(r, 0.1, 0) == Approx(0.19625));
  r.saturation_moment_Am2 = 1.0;
  CHECK(rod_moment_Am2(r, 0.1, 0) == Approx(std::tanh(0.19625)));
  CHECK(rod_moment_Am2(r, 100.0, 0) == Approx(1.0));
  r.remanence_moment_Am2 = 0.004;
  CHECK(rod_moment_Am2(r, 0.0, -1) == Approx(-0.004));
  // The field on its axis 10 cm away: 2·1e-7·m/r³ T.
  r.saturation_moment_Am2 = r.remanence_moment_Am2 = 0;
  const Eigen::Vector3d on_axis = r.position_m + Eigen::Vector3d(0, 0, 0.1);
  CHECK(source_field_uT(r, on_axis, 0.1, 0).z() == Approx(0.1 * 2 * 0.19625 / 1e-3));
  CHECK(source_field_per_A_uT(r, on_axis).z() == Approx(10 * source_field_uT(r, on_axis, 0.1, 0).z()));
}

TEST_CASE("current loop: Biot–Savart on the axis and the far field of its dipole N·i·πa²",
          "[sensors][sim][disturbance]") {
  DisturbanceSource loop;
  loop.kind = DisturbanceKind::current_loop;
  loop.position_m = Eigen::Vector3d(0.05, 0, 0);
  loop.axis = Eigen::Vector3d(1, 1, 0);
  loop.turns = 3;
  loop.radius_m = 0.02;
  const Eigen::Vector3d n = loop.axis.normalized();
  // On the axis: μ0·N·I·a²/(2(a² + z²)^{3/2}).
  for (const double z : {0.0, 0.01, 0.05}) {
    const double expect_uT =
        4e-7 * std::numbers::pi * 3 * 0.5 * 0.02 * 0.02 / (2 * std::pow(0.02 * 0.02 + z * z, 1.5)) * 1e6;
    const Eigen::Vector3d B = source_field_uT(loop, loop.position_m + z * n, 0.5, 0);
    CHECK(B.dot(n) == Approx(expect_uT).epsilon(1e-4));
    CHECK((B - B.dot(n) * n).norm() < 1e-9 * expect_uT + 1e-12);
  }
  // 1 m away, off the axis, the dipole of moment N·i·πa² to (a/r)²: 4e-4.
  const Eigen::Vector3d u(0.3, -0.6, 0.74);
  const Eigen::Vector3d m = 3 * 0.5 * std::numbers::pi * 0.02 * 0.02 * n;
  const double r = u.norm();
  const Eigen::Vector3d dipole = 0.1 * (3 * u / r * (u / r).dot(m) - m) / (r * r * r);
  CHECK((source_field_uT(loop, loop.position_m + u, 0.5, 0) - dipole).norm() < 1e-3 * dipole.norm());
  CHECK(source_remanence_uT(loop, u).norm() == 0);
}

TEST_CASE("channel state: the sign of the last current that was on, while off", "[sensors][sim][disturbance]") {
  DisturbanceChannelState s(0.001);
  CHECK(s.state() == 0);
  s.set(0.2);
  CHECK(s.state() == 0);
  s.set(0.0005);
  CHECK(s.state() == 1);
  s.set(-0.1);
  s.set(0);
  CHECK(s.state() == -1);
  CHECK(s.off());
}

namespace {

// A rod of 2 A·m²/A 9 cm from the MMC5983MA and 14 cm from the RM3100, as scenarios/sim/realistic.toml places
// the chips; a loop by the MMC5983MA.
constexpr const char* kSatellite = R"([disturbance.i_mtq_x]
kind = "torquer_rod"
position_m = [0.06, 0.10, 0.0]
axis = [1, 0, 0]
turns = 500
core_area_m2 = 7.854e-5
effective_permeability = 50.93
remanence_moment_Am2 = 0.002

[disturbance.i_heater]
kind = "current_loop"
position_m = [0.03, 0.05, 0.02]
axis = [1, 0, 1]
turns = 1
radius_m = 0.02
)";

std::vector<DisturbanceSource> parse(const std::string& text) {
  const auto doc = hh::TomlDocument::parse(text, "sim.toml");
  return parse_disturbance_sections(doc.root().section("disturbance"));
}

}  // namespace

TEST_CASE("[disturbance.CHANNEL] in a simulation config: the sources, and bad keys refused with file:line",
          "[sensors][sim][disturbance]") {
  const std::vector<DisturbanceSource> d = parse(kSatellite);
  REQUIRE(d.size() == 2);
  CHECK(d[0].channel == "i_mtq_x");
  CHECK(d[0].kind == DisturbanceKind::torquer_rod);
  CHECK(rod_moment_per_A(d[0]) == Approx(2.0).epsilon(1e-3));
  CHECK(d[1].kind == DisturbanceKind::current_loop);
  CHECK(d[1].radius_m == 0.02);
  CHECK_THROWS_WITH(parse("[disturbance.a]\nkind = \"rod\"\n"),
                    Catch::Contains("sim.toml:2") && Catch::Contains("kind"));
  CHECK_THROWS_WITH(parse("[disturbance.a]\nkind = \"current_loop\"\nposition_m = [0, 0, 0]\naxis = [0, 0, 1]\n"
                          "turns = 1\nradius_m = 0.01\ncore_area_m2 = 1e-5\n"),
                    Catch::Contains("sim.toml:7") && Catch::Contains("core_area_m2"));
  CHECK_THROWS_WITH(parse("[disturbance.a]\nkind = \"torquer_rod\"\nposition_m = [0, 0, 0]\naxis = [0, 0, 0]\n"),
                    Catch::Contains("sim.toml:4") && Catch::Contains("axis"));
  CHECK_THROWS_AS(parse("[disturbance.a]\nkind = \"torquer_rod\"\nposition_m = [0, 0, 0]\naxis = [0, 0, 1]\n"
                        "turns = 100\n"),
                  hh::InputError);  // no core_area_m2
}

TEST_CASE(
    "a SimBench through the board: each chip reads the channels' field at its own position, by the real drivers",
    "[sensors][sim][disturbance]") {
  SensorSimConfig config = hh::test::ideal_config();
  config.rm3100->imperfections.position_m = {0, -0.03, 0};
  config.mmc5983->imperfections.position_m = {0, 0.03, 0};
  DisturbanceBoard board(parse(kSatellite));
  hh::VirtualClock clock;
  const Eigen::Vector3d earth(18, -4, -42);
  SimBench bench(config, clock, board.wrap([&](const Eigen::Vector3d&) { return fixed_field(earth); }));
  hh::sensors::Rm3100Driver rm(bench.bus(), clock);
  hh::sensors::Mmc5983Driver mmc(bench.bus(), clock);
  rm.initialise();
  mmc.initialise();
  const auto& rod = board.sources()[0];
  const Eigen::Vector3d rm_pos(0, -0.03, 0), mmc_pos(0, 0.03, 0);
  // Off: the cage's field alone.
  CHECK((hh::test::field_stats(rm, 4).mean - earth).norm() < 0.05);
  // 0.1 A: tens of µT at the MMC5983MA, a few at the RM3100.
  board.set_current("i_mtq_x", 0.1);
  const Eigen::Vector3d d_mmc = 0.1 * source_field_per_A_uT(rod, mmc_pos);
  const Eigen::Vector3d d_rm = 0.1 * source_field_per_A_uT(rod, rm_pos);
  CHECK(d_mmc.norm() > 20);
  CHECK(d_rm.norm() < d_mmc.norm() / 2);
  CHECK((hh::test::field_stats(mmc, 4).mean - (earth + d_mmc)).norm() < 0.1);
  CHECK((hh::test::field_stats(rm, 4).mean - (earth + d_rm)).norm() < 0.05);
  // Back to zero: the core's remanence is left, with the sign of the last current.
  board.set_current("i_mtq_x", 0.0);
  CHECK((hh::test::field_stats(mmc, 4).mean - (earth + source_remanence_uT(rod, mmc_pos))).norm() < 0.1);
  board.set_current("i_mtq_x", -0.1);
  board.set_current("i_mtq_x", 0.0);
  CHECK((hh::test::field_stats(mmc, 4).mean - (earth - source_remanence_uT(rod, mmc_pos))).norm() < 0.1);
  // The loop adds its own field; an unknown channel is refused.
  board.set_current("i_heater", 0.5);
  const Eigen::Vector3d loop = 0.5 * source_field_per_A_uT(board.sources()[1], mmc_pos);
  CHECK(loop.norm() > 0.5);
  CHECK((hh::test::field_stats(mmc, 4).mean - (earth - source_remanence_uT(rod, mmc_pos) + loop)).norm() < 0.1);
  CHECK_THROWS_WITH(board.set_current("i_mtq_q", 1), Catch::Contains("i_mtq_q"));
}
