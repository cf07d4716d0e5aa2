// SPDX-License-Identifier: MIT
// The chips' physics beyond the linear model, each against its analytic expectation, and the population.
#include "sensors/sim/sensor_physics.hpp"

#include <cmath>
#include <numbers>
#include <random>

#include <catch2/catch.hpp>

#include "sensors/mmc5983_driver.hpp"
#include "sensors/mmc5983_registers.hpp"
#include "sensors/rm3100_driver.hpp"
#include "sensors/sim/sim_config.hpp"
#include "test_support.hpp"

using namespace hh;
using namespace hh::sensors;

namespace {
sim::SensorPhysics physics_in(const Eigen::Vector3d& field, sim::ChipImperfections imp) {
  return sim::SensorPhysics({}, sim::fixed_field(field), 1, std::move(imp));
}
}  // namespace

TEST_CASE("Nonlinearity: x + k2·x² + k3·x³ per axis", "[sensors][sim][physics]") {
  sim::ChipImperfections imp;
  imp.quadratic_per_uT = {1e-5, 0, -2e-5};
  imp.cubic_per_uT2 = {0, 3e-8, 1e-8};
  const Eigen::Vector3d b(100, -150, 50);
  const Eigen::Vector3d x = physics_in(b, imp).sensed_field_uT(0);
  CHECK(x.x() == Approx(100 + 1e-5 * 1e4));
  CHECK(x.y() == Approx(-150 + 3e-8 * -3375000));
  CHECK(x.z() == Approx(50 - 2e-5 * 2500 + 1e-8 * 125000));
}

TEST_CASE("A population's nonlinearity reaches the datasheet figure at the range's end", "[sensors][sim][physics]") {
  sim::PopulationSpread spread;
  spread.linearity_fraction = 0.005;
  spread.linearity_range_uT = 200;
  std::mt19937_64 rng(3);
  sim::MountingParams m;
  sim::ChipImperfections imp;
  sim::draw_chip(spread, rng, m, imp);
  for (int k = 0; k < 3; ++k) {
    const double worst =
        std::abs(imp.quadratic_per_uT(k)) * 200 * 200 + std::abs(imp.cubic_per_uT2(k)) * 200 * 200 * 200;
    CHECK(worst == Approx(0.005 * 200));
  }
}

TEST_CASE("Temperature: the board profile and the tempcos of sensitivity and offset", "[sensors][sim][physics]") {
  sim::ChipImperfections imp;
  imp.temperature = {22.0, 0.5, 4.0, 600.0, 0.2, 1800.0};
  const double t = 900;
  const double expected_T =
      22.0 + 0.5 * 0.25 + 4.0 * (1 - std::exp(-1.5)) + 0.2 * std::sin(2 * std::numbers::pi * 0.5);
  CHECK(imp.temperature.at_C(t) == Approx(expected_T));
  imp.sensitivity_tempco_per_C = {2e-4, 0, -1e-4};
  imp.offset_tempco_uT_per_C = {0, 0.02, 0};
  const auto phys = physics_in({40, 10, -30}, imp);
  const double dT = expected_T - 25.0;
  const Eigen::Vector3d x = phys.sensed_field_uT(t);
  CHECK(x.x() == Approx(40 * (1 + 2e-4 * dT)));
  CHECK(x.y() == Approx(10 + 0.02 * dT));
  CHECK(x.z() == Approx(-30 * (1 - 1e-4 * dT)));
}

TEST_CASE("Flicker noise: each decade an Ornstein–Uhlenbeck process of the stated variance",
          "[sensors][sim][physics]") {
  // One decade: stationary variance S_w·f_c·ln 10 and lag correlation e^(−Δt/τ), τ = 1/(2π f_c).
  const double fc = 1.0, sw = 1e-4;
  sim::FlickerNoise f(fc, sw, 9, 1);
  const double var = sw * fc * std::log(10.0);
  CHECK(f.stationary_variance() == Approx(var));
  const double dt = 0.05, tau = 1 / (2 * std::numbers::pi * fc);
  double s2 = 0, lag = 0, prev = f.at(0);
  const int n = 200000;
  for (int k = 1; k <= n; ++k) {
    const double v = f.at(k * dt);
    s2 += v * v;
    lag += v * prev;
    prev = v;
  }
  CHECK(s2 / n == Approx(var).epsilon(0.05));
  CHECK(lag / s2 == Approx(std::exp(-dt / tau)).margin(0.01));
  // Six decades: the variance grows decade by decade, the 1/f signature.
  CHECK(sim::FlickerNoise(fc, sw, 9, 6).stationary_variance() == Approx(6 * var));
}

TEST_CASE("Sample-time jitter moves the true sampling instant by the stated σ", "[sensors][sim][physics]") {
  sim::ChipImperfections imp;
  imp.sample_jitter_s = 1e-3;
  // A field ramping at 1 µT/s: the sensed value minus the nominal time is the jitter.
  sim::SensorPhysics p(
      {}, [](double t) { return Eigen::Vector3d(t, 0, 0); }, 4, imp);
  double s = 0, s2 = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const double d = p.sample_field_uT(100.0).x() - 100.0;
    s += d;
    s2 += d * d;
  }
  CHECK(s / n == Approx(0).margin(4e-3 / std::sqrt(n)));
  CHECK(std::sqrt(s2 / n) == Approx(1e-3).epsilon(0.03));
}

TEST_CASE("A population: different seeds give different chips within the stated spread", "[sensors][sim][physics]") {
  sim::SensorSimConfig base;
  base.rm3100->population.sensitivity_sigma_relative = 0.02;
  base.rm3100->population.mounting_sigma_deg = 2.0;
  base.rm3100->population.hard_iron_sigma_uT = {1, 1, 4};
  base.mmc5983->population.hard_iron_sigma_uT = {9, 14, 24};
  base.mmc5983->population.sensitivity_tempco_sigma_per_C = 3e-4;
  std::vector<Eigen::Matrix3d> ks;
  double gain2 = 0, hz2 = 0, alpha2 = 0;
  const int n = 500;
  for (int seed = 1; seed <= n; ++seed) {
    sim::SensorSimConfig c = base;
    sim::apply_seed(c, static_cast<std::uint64_t>(seed));
    const Eigen::Matrix3d s = c.rm3100->mounting.soft_iron;
    gain2 += (s.diagonal().array() - 1).square().sum() / 3;
    hz2 += std::pow(c.mmc5983->mounting.hard_iron_uT.z(), 2);
    alpha2 += c.mmc5983->imperfections.sensitivity_tempco_per_C.squaredNorm() / 3;
    if (seed <= 3) ks.push_back(s * c.rm3100->mounting.sensor_from_cage);
    // Rotations stay rotations; angles of a few degrees.
    const Eigen::Matrix3d r = c.rm3100->mounting.sensor_from_cage;
    CHECK((r * r.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-12);
    CHECK(std::acos(std::clamp((r.trace() - 1) / 2, -1.0, 1.0)) * 180 / std::numbers::pi < 6 * 2.0 * std::sqrt(3.0));
  }
  CHECK((ks[0] - ks[1]).norm() > 1e-3);
  CHECK((ks[1] - ks[2]).norm() > 1e-3);
  CHECK(std::sqrt(gain2 / n) == Approx(0.02).epsilon(0.06));
  CHECK(std::sqrt(hz2 / n) == Approx(24).epsilon(0.08));
  CHECK(std::sqrt(alpha2 / n) == Approx(3e-4).epsilon(0.06));
  // The same seed, the same chip.
  sim::SensorSimConfig a = base, b = base;
  sim::apply_seed(a, 17);
  sim::apply_seed(b, 17);
  CHECK(a.rm3100->mounting.soft_iron == b.rm3100->mounting.soft_iron);
}

TEST_CASE("MMC5983MA hysteresis: a residual offset after a large field, until the next SET",
          "[sensors][sim][mmc5983]") {
  sim::SensorSimConfig config = test::ideal_config();
  config.mmc5983->hysteresis_threshold_uT = 150;
  config.mmc5983->hysteresis_offset_uT = 0.3;
  test::FieldBench b({20.0, 0, 0}, config);
  Mmc5983Driver driver(b.bench.bus(), b.clock);
  driver.initialise();  // a SET pulse
  const double before = driver.read().field_uT.x();
  CHECK(before == Approx(20.0).margin(0.01));
  b.field = {300.0, 0, 0};
  (void)driver.read();
  b.field = {20.0, 0, 0};
  CHECK(driver.read().field_uT.x() == Approx(20.3).margin(0.01));
  driver.initialise();  // SET again: the film is re-magnetised
  CHECK(driver.read().field_uT.x() == Approx(20.0).margin(0.01));
}

TEST_CASE("MMC5983MA temperature channel reports the simulated board temperature", "[sensors][sim][mmc5983]") {
  sim::SensorSimConfig config = test::ideal_config();
  config.mmc5983->temperature_C = 21.0;
  config.mmc5983->imperfections.temperature.warmup_C = 5.0;
  config.mmc5983->imperfections.temperature.warmup_tau_s = 600.0;
  test::FieldBench b({0, 0, 0}, config);
  Mmc5983Driver driver(b.bench.bus(), b.clock);
  driver.initialise();
  for (double t : {0.0, 300.0, 1200.0, 5000.0}) {
    b.clock.advance_s(std::max(0.0, t - b.clock.now_s()));
    const double truth = b.bench.mmc5983()->temperature_at_C(b.clock.now_s());
    CHECK(truth == Approx(21.0 + 5.0 * (1 - std::exp(-b.clock.now_s() / 600.0))));
    // The 8-bit channel: within half a count (200/255/2 °C) of the truth.
    CHECK(driver.read_temperature_C() == Approx(truth).margin(100.0 / 255.0 + 1e-9));
  }
}

TEST_CASE("Each chip senses the field at its own position", "[sensors][sim][physics]") {
  sim::SensorSimConfig config = test::ideal_config();
  config.rm3100->imperfections.position_m = {0, -0.03, 0};
  config.mmc5983->imperfections.position_m = {0, 0.03, 0};
  VirtualClock clock;
  std::vector<Eigen::Vector3d> asked;
  sim::SimBench bench(config, clock, sim::SimBench::FieldAtPosition([&](const Eigen::Vector3d& p) {
                        asked.push_back(p);
                        return sim::fixed_field(Eigen::Vector3d(10, 20, 30) + 100 * p);
                      }));
  REQUIRE(asked.size() == 2);
  Rm3100Driver rm(bench.bus(), clock);
  Mmc5983Driver mmc(bench.bus(), clock);
  rm.initialise();
  mmc.initialise();
  CHECK(rm.read().field_uT.y() == Approx(17).margin(0.02));
  CHECK(mmc.read().field_uT.y() == Approx(23).margin(0.01));
}
