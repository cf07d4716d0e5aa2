// SPDX-License-Identifier: MIT
// Verdict rules and the drift summary on hand-made inputs.
#include <cmath>

#include <catch2/catch.hpp>

#include "analysis/drift.hpp"
#include "analysis/verdict.hpp"

using namespace hh::analysis;
using hh::Verdict;
using hh::store::RunStatus;

namespace {
SensorAnalysis with(Verdict v) {
  SensorAnalysis s;
  s.verdict = v;
  return s;
}
Check check(bool pass) {
  Check c;
  c.pass = pass;
  return c;
}
}  // namespace

TEST_CASE("a sensor passes when every check passes, a run only when it completed", "[analysis][verdict]") {
  CHECK(sensor_verdict({}) == Verdict::no_thresholds);
  CHECK(sensor_verdict({check(true), check(true)}) == Verdict::pass);
  CHECK(sensor_verdict({check(true), check(false)}) == Verdict::fail);
  const std::vector<SensorAnalysis> passed{with(Verdict::pass), with(Verdict::pass)};
  CHECK(run_verdict(RunStatus::complete, passed) == Verdict::pass);
  CHECK(run_verdict(RunStatus::interrupted, passed) == Verdict::incomplete);
  CHECK(run_verdict(RunStatus::running, passed) == Verdict::incomplete);
  CHECK(run_verdict(std::nullopt, passed) == Verdict::incomplete);
  CHECK(run_verdict(RunStatus::complete, {with(Verdict::pass), with(Verdict::fail)}) == Verdict::fail);
  CHECK(run_verdict(RunStatus::complete, {with(Verdict::pass), with(Verdict::no_thresholds)}) ==
        Verdict::no_thresholds);
  CHECK(run_verdict(RunStatus::complete, {}) == Verdict::no_thresholds);
}

TEST_CASE("the drift summary: largest departure from the first check and the slope per hour", "[analysis][drift]") {
  CHECK(!summarise_drift({}).max_uT);
  // 0.1 µT/h along x, checks every 10 minutes, one 0.05 µT excursion on y.
  std::vector<std::pair<double, Eigen::Vector3d>> track;
  for (int k = 0; k < 4; ++k) track.emplace_back(600.0 * k, Eigen::Vector3d(0.1 * k / 6, k == 2 ? 0.05 : 0, 0));
  const DriftSummary d = summarise_drift(track);
  REQUIRE(d.max_uT);
  CHECK(*d.max_uT == Approx(std::hypot(0.1 * 2 / 6, 0.05)));  // the third check
  REQUIRE(d.rate_uT_per_h);
  CHECK(d.rate_uT_per_h->x() == Approx(0.1));
  CHECK(d.rate_uT_per_h->z() == Approx(0).margin(1e-12));
}

TEST_CASE("a drift model through the checks is removed relative to its reference", "[analysis][drift]") {
  CHECK_FALSE(DriftModel({{0, Eigen::Vector3d::Zero()}, {10, Eigen::Vector3d::Ones()}}).active());
  DriftModel m({{0, Eigen::Vector3d(0, 0, 0)}, {100, Eigen::Vector3d(1, 0, 0)}, {200, Eigen::Vector3d(2, 0, 0)}});
  REQUIRE(m.active());
  CHECK(m.degree() == 1);
  CHECK(m.at(50).x() == Approx(0.5));
  CHECK(m.at(500).x() == Approx(2.0));  // held constant beyond the last check
  m.set_reference(Eigen::Vector3d(1, 0, 0));
  CHECK(m.at(100).norm() == Approx(0).margin(1e-12));
}
