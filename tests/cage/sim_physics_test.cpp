// SPDX-License-Identifier: MIT
// The simulated cage's physics beyond the linear model, each against its analytic expectation.
#include <cmath>
#include <numbers>
#include <random>

#include <catch2/catch.hpp>

#include "cage/sim/cage_physics.hpp"
#include "cage/sim/coil_field.hpp"
#include "cage/sim/default_cage.hpp"
#include "cage/sim/true_cage.hpp"

using namespace hh::cage::sim;

namespace {
constexpr double mu0 = 4e-7 * std::numbers::pi;

// On-axis field of a circular pair (radius r, coils at ±d/2), per ampere-turn.
double circular_pair_axial(double r, double d, double z) {
  auto loop = [&](double zc) { return mu0 * r * r / (2 * std::pow(r * r + (z - zc) * (z - zc), 1.5)); };
  return loop(d / 2) + loop(-d / 2);
}

// The default simulated cage with X driven at `amps` in positive polarity from t = 0 (relays 0, 1 closed).
struct DrivenX {
  explicit DrivenX(const SimParameters& p, double amps)
      : cage(hh::cage::sim::default_cage_config()), physics(cage, p, 0.0) {
    std::vector<bool> relays(16, false);
    relays[0] = relays[1] = true;
    physics.set_relays(0.0, relays);
    physics.set_supply(0, 0.0, 18.0, amps, true);
  }
  hh::cage::CageConfig cage;
  CagePhysics physics;
};
}  // namespace

TEST_CASE("Biot–Savart: a circular pair on its axis matches the closed form", "[cage][sim][physics]") {
  const double r = 0.5, d = 0.5;
  for (double z : {0.0, 0.1, 0.25, 0.4}) {
    const Eigen::Vector3d b = pair_field_T(CoilShape::circular, 2 * r, d, {0, 0, z});
    CHECK(b.z() == Approx(circular_pair_axial(r, d, z)).epsilon(1e-5));
    CHECK(std::abs(b.x()) < 1e-12);
  }
}

TEST_CASE("Biot–Savart: a square pair's centre field matches the design formula", "[cage][sim][physics]") {
  // Side 2a, separation 2b = γ·2a: B/I = (2µ0/(πa))·2/((1+γ²)√(2+γ²)) per turn.
  const double a = 0.5, gamma = 0.5445;
  const double expected = 2 * mu0 / (std::numbers::pi * a) * 2 / ((1 + gamma * gamma) * std::sqrt(2 + gamma * gamma));
  CHECK(pair_field_T(CoilShape::square, 2 * a, 2 * gamma * a, Eigen::Vector3d::Zero()).z() ==
        Approx(expected).epsilon(1e-12));
}

TEST_CASE("Coil inhomogeneity: identity at the centre, the pair's own profile elsewhere", "[cage][sim][physics]") {
  CoilPairLayout g;
  g.shape = CoilShape::circular;
  g.size_m = {1.0, 1.0, 1.0};
  g.spacing_m = {0.5, 0.5, 0.5};  // Helmholtz: spacing = radius
  CHECK((relative_coil_field(g, Eigen::Vector3d::Zero()) - Eigen::Matrix3d::Identity()).norm() < 1e-12);
  // Helmholtz: the axial field is flat to fourth order, −(144/125)(z/R)⁴.
  const Eigen::Matrix3d near = relative_coil_field(g, {0.0, 0.0, 0.025});
  CHECK(near(2, 2) - 1 == Approx(-144.0 / 125.0 * std::pow(0.05, 4)).margin(2e-7));
  // Off Helmholtz, the on-axis ratio is the closed form's ratio, for every pair (X along x, ...).
  g.spacing_m = {0.8, 0.8, 0.8};
  const double expected = circular_pair_axial(0.5, 0.8, 0.2) / circular_pair_axial(0.5, 0.8, 0.0);
  CHECK(relative_coil_field(g, {0.2, 0, 0})(0, 0) == Approx(expected).epsilon(1e-5));
  CHECK(relative_coil_field(g, {0, 0.2, 0})(1, 1) == Approx(expected).epsilon(1e-5));
  CHECK(relative_coil_field(g, {0, 0, 0.2})(2, 2) == Approx(expected).epsilon(1e-5));
  // A tilted centre column stays tilted and keeps its magnitude at the centre.
  Eigen::Matrix3d c = Eigen::Matrix3d::Identity() * 50;
  c(1, 0) = 0.5;
  CHECK((coil_matrix_at(c, g, Eigen::Vector3d::Zero()) - c).norm() < 1e-9);
}

TEST_CASE("Cage draws: matrix spread, axis tilt, ambient error", "[cage][sim][physics]") {
  std::mt19937_64 rng(7);
  const Eigen::Matrix3d c = Eigen::Vector3d(40, 50, 60).asDiagonal();
  double sum2 = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) sum2 += (draw_coil_matrix(c, 0.01, rng) - c).squaredNorm() / 9;
  CHECK(std::sqrt(sum2 / n) == Approx(0.5).epsilon(0.03));  // σ = 1 % of the mean diagonal 50
  double tilt2 = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Matrix3d t = tilt_coil_axes(c, 0.5, rng);
    CHECK(t.col(0).norm() == Approx(40).epsilon(1e-12));
    tilt2 += std::pow(std::acos(t.col(2).normalized().z()) * 180 / std::numbers::pi, 2);
  }
  // The tilt angle of a column is Rayleigh-distributed: E[θ²] = 2σ².
  CHECK(tilt2 / n == Approx(2 * 0.25).epsilon(0.06));
  CHECK(axis_angles_deg(c).isApprox(Eigen::Vector3d(90, 90, 90)));
  double a2 = 0;
  for (int i = 0; i < n; ++i) a2 += draw_ambient_error(0.3, rng).squaredNorm() / 3;
  CHECK(std::sqrt(a2 / n) == Approx(0.3).epsilon(0.03));
}

TEST_CASE("Ambient steps are a Poisson process, the random walk diffuses as σ√t", "[cage][sim][physics]") {
  std::mt19937_64 rng(11);
  const auto steps = draw_ambient_steps(100.0, 1000 * 3600.0, 2.0, 0.05, rng);
  CHECK(static_cast<double>(steps.size()) == Approx(2000).margin(4 * std::sqrt(2000.0)));
  CHECK(steps.front().t_s > 100.0);
  double v = 0;
  const int n = 400;
  for (int s = 0; s < n; ++s) {
    const RandomWalk walk(0.02, 0.0, static_cast<std::uint64_t>(s) + 1);
    v += walk.at(3600.0).squaredNorm() / 3;
    CHECK(walk.at(0.0).norm() == 0.0);
  }
  CHECK(std::sqrt(v / n) == Approx(0.02).epsilon(0.1));
}

TEST_CASE("Ambient: mains pickup and steps in the true ambient", "[cage][sim][physics]") {
  SimulatedCageTruth t;
  t.ambient_drift_amplitude_uT = 0;
  t.mains_pickup_uT = 0.1;
  t.mains_hz = 50;
  t.mains_phase_rad = {0, std::numbers::pi / 2, 0};
  t.ambient_steps.push_back({10.0, {0.5, 0, 0}});
  CHECK(t.ambient_uT(0.005).x() == Approx(0.1));   // a quarter period
  CHECK(t.ambient_uT(0.0).y() == Approx(0.1));     // phase 90°
  CHECK(t.ambient_uT(10.005).x() == Approx(0.6));  // after the step
  CHECK(t.ambient_uT(9.99).x() == Approx(-0.1 * std::sin(2 * std::numbers::pi * 0.5)).margin(1e-9));
}

TEST_CASE("Settling: the L/R rise plus an eddy-current tail", "[cage][sim][physics]") {
  SimParameters p = SimParameters::exact();
  p.eddy_fraction = 0.02;
  p.eddy_tau_s = 0.2;
  DrivenX x(p, 1.0);
  const double tau = x.physics.truth().supplies[0].tau_s();
  const Eigen::Vector3d column = x.physics.truth().coil_matrix_uT_per_A.col(0);
  const Eigen::Vector3d ambient = x.physics.truth().ambient_uT(0.0);
  for (double t : {0.001, 0.01, 0.1, 0.5, 2.0}) {
    const double coil = 1.0 - std::exp(-t / tau);
    const double eddy = -0.02 * std::exp(-t / 0.2);
    CHECK(x.physics.coil_currents_A(t).x() == Approx(coil).epsilon(1e-9));
    CHECK((x.physics.true_field_uT(t) - (column * (coil + eddy) + ambient)).norm() < 1e-9);
  }
}

TEST_CASE("Supplies: an offset that only the negative polarity carries", "[cage][sim][physics]") {
  SimParameters p = SimParameters::exact();
  p.supply_polarity_offset_error_A = 0.002;
  const auto cage = hh::cage::sim::default_cage_config();
  CagePhysics physics(cage, p, 0.0);
  const double extra = physics.truth().supplies[0].polarity_offset_A;
  CHECK(extra != 0.0);
  std::vector<bool> relays(16, false);
  relays[0] = relays[1] = true;
  physics.set_relays(0.0, relays);
  physics.set_supply(0, 0.0, 18.0, 1.0, true);
  CHECK(physics.coil_currents_A(10.0).x() == Approx(1.0).epsilon(1e-12));
  physics.set_supply(0, 10.0, 18.0, 0.0, false);
  relays.assign(16, false);
  relays[2] = relays[3] = true;
  physics.set_relays(20.0, relays);
  physics.set_supply(0, 20.0, 18.0, 1.0, true);
  CHECK(physics.coil_currents_A(30.0).x() == Approx(-(1.0 + extra)).epsilon(1e-12));
}

TEST_CASE("A stated cage: the negative polarity's offset is drawn from the statement, not the profile",
          "[cage][sim][physics]") {
  auto cage = hh::cage::sim::default_cage_config();
  REQUIRE(cage.uncertainty);
  cage.uncertainty->current_polarity_offset_sigma_A = {1e-3, 2e-3, 0};
  SimParameters p = SimParameters::exact();
  p.draw_from_stated_uncertainty = true;
  p.supply_polarity_offset_error_A = 0.05;  // the profile's own figure: replaced by the statement
  constexpr int kSeeds = 800;               // the RMS to 1/√(2·800) = 2.5 %
  Eigen::Vector3d sum2 = Eigen::Vector3d::Zero();
  for (int seed = 1; seed <= kSeeds; ++seed) {
    p.seed = static_cast<std::uint64_t>(seed);
    const CagePhysics physics(cage, p, 0.0);
    for (int a = 0; a < 3; ++a) sum2(a) += std::pow(physics.truth().supplies[std::size_t(a)].polarity_offset_A, 2);
  }
  const Eigen::Vector3d rms = (sum2 / kSeeds).cwiseSqrt();
  CHECK(rms.x() == Approx(1e-3).epsilon(0.1));
  CHECK(rms.y() == Approx(2e-3).epsilon(0.1));
  CHECK(rms.z() == 0.0);
}

TEST_CASE("Supplies: ripple and noise ride on a driven current only", "[cage][sim][physics]") {
  SimParameters p = SimParameters::exact();
  p.supply_ripple_A = 0.001;
  p.supply_ripple_hz = 100;
  DrivenX x(p, 1.0);
  const double phase = x.physics.truth().supplies[0].ripple_phase_rad;
  for (double t : {5.0, 5.0013, 5.0041})
    CHECK(x.physics.coil_currents_A(t).x() ==
          Approx(1.0 + 0.001 * std::sin(2 * std::numbers::pi * 100 * t + phase)).epsilon(1e-9));
  CHECK(x.physics.coil_currents_A(5.0).y() == 0.0);  // Y is not driven
  SimParameters q = SimParameters::exact();
  q.supply_noise_A = 0.001;
  DrivenX n(q, 1.0);
  double s = 0, s2 = 0;
  const int count = 20000;
  for (int k = 0; k < count; ++k) {
    const double d = n.physics.coil_currents_A(10.0 + k * 1e-3).x() - 1.0;
    s += d;
    s2 += d * d;
  }
  CHECK(s / count == Approx(0).margin(4 * 0.001 / std::sqrt(count)));
  CHECK(std::sqrt(s2 / count) == Approx(0.001).epsilon(0.03));
  CHECK(n.physics.coil_currents_A(10.5).x() == n.physics.coil_currents_A(10.5).x());  // repeatable
}

TEST_CASE("The mis-stated cage: truth_scale scales the true matrix's columns", "[cage][sim][physics]") {
  SimParameters p = SimParameters::exact();
  p.truth_scale = {1.01, 1.0, 0.99};
  const auto cage = hh::cage::sim::default_cage_config();
  const CagePhysics physics(cage, p, 0.0);
  const Eigen::Matrix3d expected = cage.coil_matrix_uT_per_A * p.truth_scale.asDiagonal();
  CHECK((physics.truth().coil_matrix_uT_per_A - expected).norm() < 1e-12);
}

TEST_CASE("New effects leave the default simulation's draws as they were", "[cage][sim][physics]") {
  const auto cage = hh::cage::sim::default_cage_config();
  SimParameters base;
  base.seed = 5;
  SimParameters more = base;
  more.supply_polarity_offset_error_A = 0.001;
  more.ambient_step_rate_per_h = 3;
  more.ambient_step_uT = 0.1;
  const CagePhysics a(cage, base, 0.0), b(cage, more, 0.0);
  CHECK(a.truth().coil_matrix_uT_per_A == b.truth().coil_matrix_uT_per_A);
  CHECK(a.truth().ambient_drift_phase_rad == b.truth().ambient_drift_phase_rad);
  for (std::size_t i = 0; i < 3; ++i) CHECK(a.truth().supplies[i].gain == b.truth().supplies[i].gain);
  CHECK(a.truth().ambient_steps.empty());
  CHECK_FALSE(b.truth().ambient_steps.empty());
}

TEST_CASE("truth_seed: one cage's truth whatever --seed; the run's events still follow --seed",
          "[cage][sim][physics]") {
  const hh::cage::CageConfig cage = hh::cage::sim::default_cage_config();
  SimParameters p;
  p.ambient_step_rate_per_h = 5;
  p.ambient_step_uT = 0.05;
  p.truth_seed = 7;
  SimParameters q = p;
  p.seed = 1;
  q.seed = 2;
  const CagePhysics a(cage, p, 0.0), b(cage, q, 0.0);
  CHECK(a.truth().coil_matrix_uT_per_A == b.truth().coil_matrix_uT_per_A);
  for (std::size_t i = 0; i < 3; ++i) CHECK(a.truth().supplies[i].gain == b.truth().supplies[i].gain);
  CHECK(a.truth().ambient_steps.size() + b.truth().ambient_steps.size() > 0);
  const bool same_steps =
      a.truth().ambient_steps.size() == b.truth().ambient_steps.size() &&
      (a.truth().ambient_steps.empty() || a.truth().ambient_steps.front().t_s == b.truth().ambient_steps.front().t_s);
  CHECK_FALSE(same_steps);
  // Without it, each seed draws its own cage; with truth_seed = seed, exactly the seed's cage.
  SimParameters r = p, s = q;
  r.truth_seed.reset();
  s.truth_seed.reset();
  CHECK(CagePhysics(cage, r, 0.0).truth().coil_matrix_uT_per_A !=
        CagePhysics(cage, s, 0.0).truth().coil_matrix_uT_per_A);
  SimParameters t = r;
  t.truth_seed = r.seed;
  CHECK(CagePhysics(cage, t, 0.0).truth().coil_matrix_uT_per_A ==
        CagePhysics(cage, r, 0.0).truth().coil_matrix_uT_per_A);
}
