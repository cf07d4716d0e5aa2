// SPDX-License-Identifier: MIT
// The budget's cage lines against the spread of the very same fit over many cage draws, the chip and its
// noise held fixed: the coil-matrix and ambient lines (refits at ±1σ of each common input) must equal the
// standard deviation of the estimates over 2000 independent draws of the true cage, for the vector fit and for
// the known-magnitude fit in its symmetric gauge. A Monte Carlo of 100 seeded draws per source, as the
// analysis once ran, missed the latter's S_xx by 11 % in every run (docs/figures.md).
#include <cmath>
#include <cstdint>
#include <functional>
#include <random>

#include <catch2/catch.hpp>

#include "calib/calibrate.hpp"
#include "metrology/budget.hpp"
#include "metrology/symmetric_gauge.hpp"
#include "synthetic_campaign.hpp"

using namespace hh::metrology;
using hh::metrology::test::make_campaign;

namespace {

// The known-magnitude fit, each set point held to its own |B|, in the symmetric gauge it determines.
FitFunction known_magnitude_fit() {
  return [](const Samples& raw, const Samples&, const Eigen::VectorXd& m) {
    hh::calib::CalibrationOptions o;
    o.model = hh::calib::Model::full;
    o.compute_coverage = false;
    const hh::calib::CalibrationResult r = hh::calib::calibrate(raw, m, o);
    return symmetric_gauge({r.Kc, r.bc});
  };
}

// The standard deviation per parameter of the fit over `draws` draws of the true field (what `true_field`
// makes of a normal generator), with the readings fixed.
Vector12d spread_of_fit(
    const FitFunction& fit, const CampaignPoints& p, int draws, std::uint64_t seed,
    const std::function<Samples(std::mt19937_64&, std::normal_distribution<double>&)>& true_field) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  Vector12d sum = Vector12d::Zero(), sum2 = Vector12d::Zero();
  for (int d = 0; d < draws; ++d) {
    const Samples B = true_field(rng, normal);
    const Vector12d x = pack(fit(p.raw_uT, B, B.colwise().norm().transpose()));
    sum += x;
    sum2 += x.cwiseAbs2();
  }
  const Vector12d mean = sum / draws;
  return ((sum2 / draws - mean.cwiseAbs2()) * draws / (draws - 1.0)).cwiseMax(0.0).cwiseSqrt();
}

// ... over true cages drawn from the stated coil matrix and ambient σ (per element, per axis).
Vector12d spread_over_cages(const FitFunction& fit, const CampaignPoints& p, const CageUncertainty& u, int draws) {
  return spread_of_fit(fit, p, draws, 20261222, [&](std::mt19937_64& rng, std::normal_distribution<double>& normal) {
    Eigen::Matrix3d C = p.coil_uT_per_A;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) C(r, c) += std::sqrt(u.coil_matrix_covariance(3 * r + c, 3 * r + c)) * normal(rng);
    Eigen::Vector3d A = p.ambient_uT;
    for (int a = 0; a < 3; ++a) A[a] += u.ambient_sigma_uT[a] * normal(rng);
    return Samples((C * p.current_A).colwise() + A);
  });
}

void check_cage_lines(const FitFunction& fit, const char* name) {
  CageUncertainty u;
  u.coil_matrix_covariance = coil_covariance_relative(hh::metrology::test::configured_coil_matrix(), 3e-3);
  u.ambient_sigma_uT = {0.3, 0.3, 0.3};
  std::mt19937_64 rng(7);
  const auto c = make_campaign(rng, CageUncertainty{}, {.directions = 60});
  PropagationOptions o;
  o.method = Propagation::monte_carlo;
  o.draws = 100;
  const Budget b = propagate_budget(fit, c.points, u, o);
  const Matrix12d cage = b.line("cage_coil_matrix").covariance + b.line("cage_ambient").covariance;
  constexpr int kDraws = 2000;  // the σ of the spread to 1/√(2·2000) = 1.6 %
  const Vector12d spread = spread_over_cages(fit, c.points, u, kDraws);
  for (int k = 0; k < 12; ++k) {
    if (spread[k] < 1e-6 * spread.maxCoeff()) continue;  // a parameter the gauge fixes
    INFO(name << " parameter " << k << ": budget σ " << std::sqrt(cage(k, k)) << ", spread over " << kDraws
              << " cage draws " << spread[k]);
    CHECK(std::sqrt(cage(k, k)) == Approx(spread[k]).epsilon(0.06));
  }
}

}  // namespace

TEST_CASE("the cage lines equal the vector fit's spread over 2000 cage draws") {
  check_cage_lines(hh::metrology::test::vector_fit_function(), "vector");
}

TEST_CASE("the cage lines equal the known-magnitude fit's spread over 2000 cage draws (symmetric gauge)") {
  check_cage_lines(known_magnitude_fit(), "known_magnitude");
}

TEST_CASE("the common inputs' lines carry no sampling error: independent of the random seed") {
  CageUncertainty u;
  u.coil_matrix_covariance = coil_covariance_relative(hh::metrology::test::configured_coil_matrix(), 3e-3);
  u.ambient_sigma_uT = {0.3, 0.2, 0.4};
  u.current_gain_sigma = Eigen::Vector3d::Constant(3e-4);
  u.current_offset_sigma_A = Eigen::Vector3d::Constant(5e-4);
  u.coil_temperature_scale_sigma = 4e-5;
  std::mt19937_64 rng(11);
  const auto c = make_campaign(rng, CageUncertainty{}, {.directions = 30});
  PropagationOptions a, b;
  a.method = b.method = Propagation::monte_carlo;
  a.draws = b.draws = 50;
  a.random_seed = 1;
  b.random_seed = 2;
  const FitFunction fit = known_magnitude_fit();
  const Budget x = propagate_budget(fit, c.points, u, a), y = propagate_budget(fit, c.points, u, b);
  for (const char* s : {"cage_coil_matrix", "cage_ambient", "supply_current", "temperature"}) {
    INFO(s);
    CHECK(x.line(s).covariance.trace() > 0);
    CHECK((x.line(s).covariance - y.line(s).covariance).norm() <= 1e-12 * x.line(s).covariance.norm());
  }
  // The noise line is drawn: another seed, another (equally valid) estimate.
  CHECK(x.line("noise").covariance != y.line("noise").covariance);
}

namespace {

// ... over drawn offsets p of the negative polarity (I_true = I + p where I < 0, p ~ N(0, σ) per axis).
Vector12d spread_over_polarity_offsets(const FitFunction& fit, const CampaignPoints& p, const Eigen::Vector3d& sigma,
                                       int draws) {
  return spread_of_fit(fit, p, draws, 20261223, [&](std::mt19937_64& rng, std::normal_distribution<double>& normal) {
    Samples I = p.current_A;
    for (int a = 0; a < 3; ++a) {
      const double offset = sigma[a] * normal(rng);
      for (Eigen::Index i = 0; i < I.cols(); ++i)
        if (p.current_A(a, i) < 0) I(a, i) += offset;
    }
    return Samples((p.coil_uT_per_A * I).colwise() + p.ambient_uT);
  });
}

void check_polarity_line(const FitFunction& fit, Propagation method, const char* name) {
  CageUncertainty u;
  u.current_polarity_offset_sigma_A = {5e-3, 3e-3, 4e-3};
  std::mt19937_64 rng(13);
  const auto c = make_campaign(rng, CageUncertainty{}, {.directions = 60});
  PropagationOptions o;
  o.method = method;
  const Budget b = propagate_budget(fit, c.points, u, o);
  const Matrix12d line = b.line("supply_current").covariance;  // nothing else of the supplies is stated
  constexpr int kDraws = 2000;
  const Vector12d spread = spread_over_polarity_offsets(fit, c.points, u.current_polarity_offset_sigma_A, kDraws);
  REQUIRE(spread.maxCoeff() > 0);
  for (int k = 0; k < 12; ++k) {
    if (spread[k] < 1e-3 * spread.maxCoeff()) continue;
    INFO(name << " parameter " << k << ": budget σ " << std::sqrt(line(k, k)) << ", spread over " << kDraws
              << " drawn polarity offsets " << spread[k]);
    CHECK(std::sqrt(line(k, k)) == Approx(spread[k]).epsilon(0.06));
  }
}

}  // namespace

TEST_CASE("the negative polarity's own offset: its supply_current line equals the fit's spread over 2000 draws") {
  check_polarity_line(hh::metrology::test::vector_fit_function(), Propagation::linearised, "vector, linearised");
  check_polarity_line(hh::metrology::test::vector_fit_function(), Propagation::monte_carlo, "vector, refits");
  check_polarity_line(known_magnitude_fit(), Propagation::monte_carlo, "known_magnitude, refits");
}
