// SPDX-License-Identifier: MIT
// The settle check on dwells whose instants are spread over the mains phase (scenarios' mains_Hz): pickup and
// ripple that differ between a dwell's thirds are not a settling transient, and a transient still is.
#include "analysis/settle_check.hpp"

#include <cmath>
#include <numbers>
#include <random>

#include <catch2/catch.hpp>

using namespace hh;
using namespace hh::analysis;

namespace {

constexpr int kSetpoints = 80;
constexpr int kSamples = 30;      // a 3 s dwell at 10 Hz
constexpr double kPeriods = 149;  // the whole mains periods the 30 instants span (coprime with 30), as planned

struct Dwells {
  RunRecord run;
  SensorSamples samples;
};

// White noise σ_w per sample; mains pickup (50 Hz) and ripple (100 Hz) of random phase per dwell; a transient of
// `transient_uT` decaying with 0.3 s at the dwell's start.
Dwells make_dwells(std::uint64_t seed, const char* mains_meta, double pickup_uT, double transient_uT) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> phase(0, 2 * std::numbers::pi);
  Dwells d;
  d.run.meta.emplace(store::meta_key::mains_hz, mains_meta);
  const double sigma_w = 0.01;
  double t0 = 0;
  for (int i = 0; i < kSetpoints; ++i) {
    store::SetpointRecord p;
    p.index = i;
    p.role = store::SetpointRole::fit;
    p.commanded_uT = {30.0 * std::cos(i), 30.0 * std::sin(i), 10.0 * (i % 3)};
    p.t_start_s = t0;
    p.t_end_s = t0 + 3;
    d.run.setpoints.push_back(p);
    const double a = phase(rng), b = phase(rng);
    for (int k = 0; k < kSamples; ++k) {
      const double t = t0 + k * kPeriods / (50.0 * kSamples);
      const double mains = pickup_uT * std::sin(2 * std::numbers::pi * 50 * t + a) +
                           0.4 * pickup_uT * std::sin(2 * std::numbers::pi * 100 * t + b);
      const double settle = transient_uT * std::exp(-(t - t0) / 0.3);
      Eigen::Vector3d v;
      for (int axis = 0; axis < 3; ++axis)
        v(axis) = 20.0 * axis + mains * (1 + 0.3 * axis) + settle + sigma_w * gauss(rng);
      d.samples.raw_by_setpoint[i].push_back(v);
      d.samples.t_by_setpoint[i].push_back(t);
    }
    t0 += 3.7 + 0.0123 * i;  // dwells start at unrelated mains phases
  }
  return d;
}

}  // namespace

TEST_CASE("settle check: mains pickup across a dwell's thirds is removed where the run spread its instants",
          "[analysis][settle]") {
  // Pickup 5x the white noise: each third keeps a different part of it.
  std::size_t flagged_without = 0, flagged_with = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Dwells raw = make_dwells(seed, "0", 0.05, 0);
    flagged_without += settle_check(raw.samples, raw.run, nullptr).failed.size();
    const Dwells spread = make_dwells(seed, "50", 0.05, 0);
    const SettleCheck c = settle_check(spread.samples, spread.run, nullptr);
    CHECK(c.n_checked == kSetpoints);
    // The pooled noise is the white noise, not the pickup.
    CHECK(c.noise_uT.maxCoeff() < 0.0115);
    CHECK(c.noise_uT.minCoeff() > 0.0088);
    flagged_with += c.failed.size();
  }
  // Without the removal nearly every dwell is flagged; with it the 1 % campaign-wide false alarm over 20
  // campaigns allows 0.2 on average (3 or more has a chance below 0.2 %).
  CHECK(flagged_without > 20 * kSetpoints / 2);
  CHECK(flagged_with <= 2);
}

TEST_CASE("settle check: a settling transient is flagged with the mains removed", "[analysis][settle]") {
  const Dwells d = make_dwells(7, "50", 0.05, 0.1);  // a third of the dwell 29 nT above the last
  const SettleCheck c = settle_check(d.samples, d.run, nullptr);
  CHECK(c.failed.size() > kSetpoints * 9 / 10);
}

TEST_CASE("settle check: with evenly spaced samples and no pickup the thirds are the two means",
          "[analysis][settle]") {
  // No mains columns: the difference is mean(first third) − mean(last third), its variance 2σ²/n₃.
  Dwells d = make_dwells(3, "0", 0, 0);
  const SettleCheck c = settle_check(d.samples, d.run, nullptr);
  const auto& v = d.samples.raw_by_setpoint.at(*c.worst_setpoint);
  Eigen::Vector3d first = Eigen::Vector3d::Zero(), last = Eigen::Vector3d::Zero();
  for (int k = 0; k < 10; ++k) {
    first += v[std::size_t(k)] / 10.0;
    last += v[std::size_t(kSamples - 10 + k)] / 10.0;
  }
  CHECK(std::abs((first - last).norm() - c.worst_difference_uT) < 1e-12);
}

TEST_CASE("run_meta mains_hz: 0, 50, 60 or absent; anything else names the key", "[analysis][settle]") {
  RunRecord run;
  CHECK(run.mains_hz() == 0);
  run.meta[std::string(store::meta_key::mains_hz)] = "60";
  CHECK(run.mains_hz() == 60);
  run.meta[std::string(store::meta_key::mains_hz)] = "55";
  CHECK_THROWS_WITH(run.mains_hz(), Catch::Contains("run_meta 'mains_hz': expected 0, 50 or 60, got '55'"));
}
