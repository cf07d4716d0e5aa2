// SPDX-License-Identifier: MIT
// The residual ambient common to every instrument (calib/noise_model.hpp, common_drift_level; the joint fit's
// whitening, calib/joint_solver.hpp): its covariance against the dense matrix it stands for, its level recovered
// from residuals over many draws of a truth that is not its model, and none found where there is none.
#include <cmath>
#include <random>

#include <Eigen/Cholesky>
#include <catch2/catch.hpp>

#include "calib/joint_solver.hpp"
#include "calib/noise_model.hpp"

using namespace hh::calib;

namespace {

// A campaign's observations without a model: M set points, the reference (channel 0) and `sensors` three-axis
// sensors at each (every fifth set point without the second sensor: gaps in a channel's series), each with its
// ambient gain (the field's direction for the reference, a sensing axis a little off the cage's for a sensor).
struct Observations {
  joint::Problem problem;
  std::vector<int> rank, instrument;
  std::vector<Eigen::Vector3d> gain;
};

Observations campaign(int M, int sensors, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  Observations l;
  l.problem.sensors = sensors;
  l.problem.setpoints.resize(std::size_t(M));
  for (int k = 0; k < M; ++k) {
    l.problem.time_order.push_back(k);
    const Eigen::Vector3d u = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    l.problem.observations.push_back({k, 0, 0.0, 4e-6});
    l.rank.push_back(k);
    l.instrument.push_back(0);
    l.gain.push_back(u);
    for (int s = 0; s < sensors; ++s) {
      if (s == 1 && k % 5 == 4) continue;
      for (int a = 0; a < 3; ++a) {
        l.problem.observations.push_back({k, 1 + 3 * s + a, 0.0, 9e-6 * (1 + s)});
        l.rank.push_back(k);
        l.instrument.push_back(1 + s);
        Eigen::Vector3d axis = Eigen::Vector3d::Unit(a);
        axis += 0.02 * Eigen::Vector3d(g(rng), g(rng), g(rng));
        l.gain.push_back(axis);
      }
    }
  }
  return l;
}

}  // namespace

TEST_CASE("common drift: the joint whitening is the inverse square root of the dense covariance", "[noise][joint]") {
  std::mt19937_64 rng(11);
  Observations l = campaign(30, 2, rng);
  const auto& p = l.problem;
  const auto n = static_cast<Eigen::Index>(p.observations.size());
  joint::NoiseState ns;
  const int C = p.channels();
  for (int c = 0; c < C; ++c) {
    ns.nugget.push_back(1e-6 * (c + 1));
    ns.ar.push_back(c % 2 ? 2e-5 : 0.0);
    ns.rho.push_back(c % 2 ? 0.7 : 0.0);
  }
  ns.common = 5e-5;
  ns.common_rho = 0.9;
  ns.common_nugget = 1e-5;
  ns.gain = l.gain;
  // Σ: white + nugget on the diagonal, each channel's AR(1) over its set points, the common part across them all.
  Eigen::MatrixXd S = common_drift_covariance(l.rank, l.gain, ns.common, ns.common_rho, ns.common_nugget);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) {
      const auto& a = p.observations[std::size_t(i)];
      const auto& b = p.observations[std::size_t(j)];
      if (a.channel != b.channel) continue;
      const auto c = std::size_t(a.channel);
      S(i, j) += ns.ar[c] * std::pow(ns.rho[c], std::abs(a.setpoint - b.setpoint));
      if (i == j) S(i, j) += a.v_white + ns.nugget[c];
    }
  const joint::Whitener w(p, ns);
  Eigen::MatrixXd W = Eigen::MatrixXd::Identity(n, n);
  w.forward(W);
  const Eigen::MatrixXd I = W * S * W.transpose();
  CHECK((I - Eigen::MatrixXd::Identity(n, n)).cwiseAbs().maxCoeff() < 1e-8);
  // The adjoint is the transpose, and a vector is whitened as the matrix's columns are.
  Eigen::MatrixXd Wt = Eigen::MatrixXd::Identity(n, n);
  w.adjoint(Wt);
  CHECK((Wt - W.transpose()).cwiseAbs().maxCoeff() < 1e-10);
  Eigen::VectorXd e = Eigen::VectorXd::LinSpaced(n, -1, 1);
  const Eigen::VectorXd we = W * e;
  w.forward(e);
  CHECK((e - we).cwiseAbs().maxCoeff() < 1e-10);
  // Without the common part the channel-by-channel filter: the cross-channel terms are gone.
  ns.common = 0;
  ns.common_nugget = 0;
  const joint::Whitener w0(p, ns);
  Eigen::MatrixXd W0 = Eigen::MatrixXd::Identity(n, n);
  w0.forward(W0);
  const Eigen::MatrixXd S0 = S - common_drift_covariance(l.rank, l.gain, 5e-5, 0.9, 1e-5);
  CHECK((W0 * S0 * W0.transpose() - Eigen::MatrixXd::Identity(n, n)).cwiseAbs().maxCoeff() < 1e-8);
}

namespace {

// Residuals of a truth that is not the model: the common field a random walk less its straight line over the
// campaign (what a drift polynomial leaves) with steps of its own now and then, plus a part new at every set point
// (σ `fresh_uT`), and per channel white noise and an AR(1) of its own; both 0 leave the channels' own noise only.
Eigen::VectorXd residuals(const Observations& l, double walk_uT, double fresh_uT, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  const int M = static_cast<int>(l.problem.setpoints.size());
  std::vector<Eigen::Vector3d> x(std::size_t(M), Eigen::Vector3d::Zero());
  for (int k = 1; k < M; ++k) {
    x[std::size_t(k)] = x[std::size_t(k - 1)] + walk_uT * Eigen::Vector3d(g(rng), g(rng), g(rng));
    if (k % 97 == 50) x[std::size_t(k)] += 3 * walk_uT * Eigen::Vector3d(g(rng), g(rng), g(rng));
  }
  // Less the least-squares line per component.
  const double tm = 0.5 * (M - 1);
  double stt = 0;
  for (int k = 0; k < M; ++k) stt += (k - tm) * (k - tm);
  for (int a = 0; a < 3; ++a) {
    double mean = 0, slope = 0;
    for (int k = 0; k < M; ++k) mean += x[std::size_t(k)](a) / M;
    for (int k = 0; k < M; ++k) slope += (k - tm) * x[std::size_t(k)](a) / stt;
    for (int k = 0; k < M; ++k) x[std::size_t(k)](a) -= mean + slope * (k - tm);
  }
  for (auto& v : x) v += fresh_uT * Eigen::Vector3d(g(rng), g(rng), g(rng));
  const auto n = static_cast<Eigen::Index>(l.rank.size());
  Eigen::VectorXd r(n);
  std::vector<double> own(std::size_t(l.problem.channels()), 0.0);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& ob = l.problem.observations[std::size_t(i)];
    double& a = own[std::size_t(ob.channel)];
    a = 0.8 * a + 0.6 * 0.003 * g(rng);
    r(i) = l.gain[std::size_t(i)].dot(x[std::size_t(l.rank[std::size_t(i)])]) + std::sqrt(ob.v_white) * g(rng) + a;
  }
  return r;
}

}  // namespace

TEST_CASE("common drift: its level is recovered from residuals; independent channels show none, over 200 draws",
          "[noise]") {
  std::mt19937_64 rng(12);
  const Observations l = campaign(400, 2, rng);
  constexpr int kDraws = 200;
  double level = 0, fresh = 0, rho = 0;
  int found = 0, found_absent = 0;
  for (int d = 0; d < kDraws; ++d) {
    const Eigen::VectorXd r = residuals(l, 0.0006, 0.002, rng);
    const CommonDriftEstimate e = common_drift_level(l.rank, l.instrument, l.gain, r, 20);
    level += e.level_uT2 / kDraws;
    fresh += e.per_dwell_uT2 / kDraws;
    rho += e.correlation / kDraws;
    found += e.level_uT2 > 0;
    const CommonDriftEstimate none =
        common_drift_level(l.rank, l.instrument, l.gain, residuals(l, 0.0, 0.0, rng), 20);
    found_absent += none.level_uT2 + none.per_dwell_uT2 > 0;
  }
  // A random walk of step s over M set points, less its least-squares line, has mean variance s²·(M² − 4)/(15·M)
  // per component (averaged over the campaign).
  const double s = 0.0006, M = 400;
  const double truth = s * s * (M * M - 4) / (15 * M);
  CHECK(found >= kDraws * 95 / 100);
  // The steps (four per campaign, 3 s each) add a little to the walk's own variance.
  CHECK(level == Approx(truth).epsilon(0.25));
  CHECK(fresh == Approx(4e-6).epsilon(0.3));
  CHECK(rho > 0.9);
  CHECK(found_absent <= kDraws / 10);
}
