// SPDX-License-Identifier: MIT
// The noise model's pieces (calib/noise_model.hpp): the within-dwell scatter with mains harmonics removed, the
// method-of-moments excess, the Newey–West sum.
#include "calib/noise_model.hpp"

#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/Cholesky>
#include <catch2/catch.hpp>

using namespace hh::calib;

namespace {

// n samples over one dwell of white noise σ plus 50 Hz pickup and 100 Hz ripple of amplitude a, at instants
// `interval` apart from t0.
Eigen::Matrix3Xd dwell(std::mt19937_64& rng, int n, double t0, double interval, double sigma, double a,
                       Eigen::VectorXd& t) {
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> phase(0, 2 * std::numbers::pi);
  const double p1 = phase(rng), p2 = phase(rng);
  t.resize(n);
  Eigen::Matrix3Xd v(3, n);
  for (int k = 0; k < n; ++k) {
    t(k) = t0 + k * interval;
    const double pickup =
        a * std::sin(2 * std::numbers::pi * 50 * t(k) + p1) + a * std::sin(2 * std::numbers::pi * 100 * t(k) + p2);
    for (int r = 0; r < 3; ++r) v(r, k) = 5 + sigma * g(rng) + pickup;
  }
  return v;
}

}  // namespace

TEST_CASE("noise model: the within-dwell scatter is the white noise, mains pickup and ripple removed", "[noise]") {
  std::mt19937_64 rng(3);
  const double sigma = 0.015, a = 0.02;
  double ss_spread = 0, dof_spread = 0, ss_plain = 0, dof_plain = 0, ss_alias = 0, dof_alias = 0;
  for (int d = 0; d < 2000; ++d) {
    Eigen::VectorXd t;
    // Ten samples whose instants step through the mains phase (51 periods over the dwell): pickup varies within it.
    const Eigen::Matrix3Xd v = dwell(rng, 10, 1.7 * d, 0.102, sigma, a, t);
    const DwellScatter s = dwell_scatter(t, v, 50);
    ss_spread += s.ss_uT2.sum() / 3;
    dof_spread += s.dof;
    const DwellScatter plain = dwell_scatter(t, v, 0);
    ss_plain += plain.ss_uT2.sum() / 3;
    dof_plain += plain.dof;
    // Samples 0.1 s apart see the mains at one phase: the pickup is a constant of the dwell, not scatter.
    const Eigen::Matrix3Xd w = dwell(rng, 10, 1.7 * d, 0.1, sigma, a, t);
    const DwellScatter alias = dwell_scatter(t, w, 50);
    ss_alias += alias.ss_uT2.sum() / 3;
    dof_alias += alias.dof;
    if (d == 0) {
      CHECK(s.dof == 5);
      CHECK(plain.dof == 9);
      CHECK(alias.dof == 9);  // the harmonics' columns are the mean's: dropped, nothing counted for them
    }
  }
  CHECK(std::sqrt(ss_spread / dof_spread) == Approx(sigma).epsilon(0.02));
  CHECK(std::sqrt(ss_alias / dof_alias) == Approx(sigma).epsilon(0.02));
  // About the mean alone the spread instants count the pickup as noise: each sinusoid's Σ sin² over the ten evenly
  // spread phases is 5·a², over 9 degrees of freedom.
  CHECK(std::sqrt(ss_plain / dof_plain) == Approx(std::sqrt(sigma * sigma + 2 * 5 * a * a / 9)).epsilon(0.02));
}

TEST_CASE("noise model: too few samples for the harmonics fall back to the mean; one sample has no scatter",
          "[noise]") {
  Eigen::VectorXd t(3);
  t << 0, 0.0102, 0.0204;
  Eigen::Matrix3Xd v(3, 3);
  v << 1, 2, 3, 1, 1, 1, 0, 0, 3;
  const DwellScatter s = dwell_scatter(t, v, 50);
  CHECK(s.dof == 2);
  CHECK(s.ss_uT2(0) == Approx(2.0));
  CHECK(s.ss_uT2(1) == Approx(0.0).margin(1e-15));
  CHECK(dwell_scatter(t.head(1), v.leftCols(1), 50).dof == 0);
}

TEST_CASE("noise model: the excess per dwell by the method of moments", "[noise]") {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0, 1);
  const int n = 20000;
  Eigen::VectorXd r(n), v(n), h = Eigen::VectorXd::Constant(n, 0.02);
  for (int k = 0; k < n; ++k) {
    v(k) = k % 4 == 0 ? 1e-4 : 4e-4;
    r(k) = std::sqrt(0.98 * (v(k) + 9e-4)) * g(rng);
  }
  CHECK(excess_variance(r, v, h) == Approx(9e-4).epsilon(0.03));
  // None: never negative.
  for (int k = 0; k < n; ++k) r(k) = std::sqrt(0.5 * v(k)) * g(rng);
  CHECK(excess_variance(r, v, h) == 0);
}

TEST_CASE("noise model: Newey–West over zero lags is the sum of the scores' outer products", "[noise]") {
  Eigen::MatrixXd g(2, 4);
  g << 1, -1, 2, 0, 0.5, 1, -1, 3;
  CHECK((newey_west(g, 0) - g * g.transpose()).norm() < 1e-12);
  // One lag: plus half of each neighbour pair, both ways.
  Eigen::MatrixXd expected = g * g.transpose();
  for (int t = 1; t < 4; ++t)
    expected += 0.5 * (g.col(t) * g.col(t - 1).transpose() + g.col(t - 1) * g.col(t).transpose());
  CHECK((newey_west(g, 1) - expected).norm() < 1e-12);
}

namespace {

// Instants every dt_s over span_s.
Eigen::VectorXd instants(double span_s, double dt_s) {
  const auto n = static_cast<Eigen::Index>(span_s / dt_s) + 1;
  Eigen::VectorXd t(n);
  for (Eigen::Index k = 0; k < n; ++k) t(k) = dt_s * double(k);
  return t;
}

}  // namespace

TEST_CASE("noise model: the flicker covariance follows the 1/f law in the campaign's mean and trend", "[noise]") {
  // The mean of h/f noise over T, down to f_l: h·(ln(1/(π·f_l·T)) + 3/2 − γ − ln 2) (∫ sin²ω/ω³ from π·f_l·T);
  // its Legendre P1 coefficient: h·9/4, whatever T (1/f noise has no scale).
  const double h = 1.6e-5, T = 2000, low = 1.0 / 86400;
  const Eigen::VectorXd t = instants(T, 2.0);
  const Eigen::MatrixXd V = flicker_covariance(t, h, low, 0.1);
  const auto n = t.size();
  const Eigen::VectorXd mean_w = Eigen::VectorXd::Constant(n, 1.0 / double(n));
  const double expected_mean =
      h * (std::log(1 / (std::numbers::pi * low * T)) + 1.5 - std::numbers::egamma - std::numbers::ln2);
  CHECK(mean_w.dot(V * mean_w) == Approx(expected_mean).epsilon(0.1));
  Eigen::VectorXd p1(n);
  for (Eigen::Index k = 0; k < n; ++k) p1(k) = 3.0 * (2 * t(k) / T - 1) / double(n);  // (3/2)∫P1·x dτ as a sum
  CHECK(p1.dot(V * p1) == Approx(2.25 * h).epsilon(0.1));
  // The band's variance, and nothing without a level or a band.
  CHECK(V(0, 0) == Approx(h * std::log(0.1 / low)).epsilon(1e-9));
  CHECK(flicker_covariance(t, 0, low, 0.1).norm() == 0);
  CHECK(flicker_covariance(t, h, 0.1, low).norm() == 0);
}

TEST_CASE("noise model: the flicker level is recovered from residuals; white and per-dwell noise give none",
          "[noise]") {
  // 600 dwell means over 20 minutes: white 9 nT each, plus 1/f noise of level 16 nT² (an MMC5983MA's).
  const double h = 1.6e-5, white = 8.1e-5;
  const Eigen::VectorXd t = instants(1200, 2.0);
  const auto n = t.size();
  const Eigen::MatrixXd V = Eigen::MatrixXd::Identity(n, n) * white;
  const Eigen::MatrixXd L = Eigen::MatrixXd(flicker_covariance(t, h, 1.0 / 86400, 0.25).llt().matrixL());
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0, 1);
  auto draw = [&](double level) {
    Eigen::VectorXd z(n), w(n);
    for (Eigen::Index k = 0; k < n; ++k) {
      z(k) = g(rng);
      w(k) = std::sqrt(white) * g(rng);
    }
    return Eigen::VectorXd(w + (level > 0 ? Eigen::VectorXd(L * z) : Eigen::VectorXd::Zero(n)));
  };
  constexpr int kDraws = 200;
  double with = 0, without = 0;
  int found = 0, spurious = 0;
  for (int k = 0; k < kDraws; ++k) {
    const FlickerEstimate a = flicker_level(t, draw(h), V, 4.0);
    const FlickerEstimate b = flicker_level(t, draw(0), V, 4.0);
    CHECK(a.octaves >= 4);
    with += a.level_uT2 / kDraws;
    without += b.level_uT2 / kDraws;
    found += a.level_uT2 > 0;
    spurious += b.level_uT2 > 0;
  }
  CHECK(with == Approx(h).epsilon(0.15));
  CHECK(found >= kDraws * 95 / 100);
  CHECK(spurious <= kDraws / 10);  // the 2-standard-error rule: a few per cent
  CHECK(without < 0.1 * h);
  // Too short a span to tell: no octave, no level.
  CHECK(flicker_level(t.head(10), draw(h).head(10), V.topLeftCorner(10, 10), 4.0).octaves == 0);
}
