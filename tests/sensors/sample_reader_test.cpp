// SPDX-License-Identifier: MIT
// read_samples: pacing, statistics over the good samples, and a frozen run reported whole as frozen.
#include "sensors/sample_reader.hpp"

#include <set>

#include <catch2/catch.hpp>

#include "sensors/rm3100_driver.hpp"
#include "sensors/sim/sim_config.hpp"
#include "test_support.hpp"

using namespace hh;

namespace {
struct Passed {
  sensors::Sample sample;
  double t_s;
  std::string flag;
};
}  // namespace

TEST_CASE("read_samples paces at the rate and averages the good samples", "[sensors][reader]") {
  const sensors::sim::SensorSimConfig config;  // the default chips, with noise
  test::FieldBench bench({10.0, -20.0, 40.0}, config);
  sensors::Rm3100Driver driver(bench.bench.bus(), bench.clock);
  driver.initialise();
  std::vector<Passed> passed;
  const auto summary = sensors::read_samples(driver, bench.clock, {11, 20.0},
                                             [&](const sensors::Sample& s, double t_s, const std::string& flag) {
                                               passed.push_back({s, t_s, flag});
                                             });
  REQUIRE(passed.size() == 11);
  CHECK(summary.good == 11);
  CHECK(summary.flagged() == 0);
  CHECK(summary.span_s == Approx(0.5).margin(2e-3));
  CHECK(summary.achieved_rate_hz() == Approx(20.0).epsilon(0.01));
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : passed) {
    CHECK(p.flag.empty());
    mean += p.sample.field_uT / 11.0;
  }
  CHECK((summary.mean_uT - mean).norm() < 1e-9);
  CHECK(summary.sigma_uT.maxCoeff() > 0);
  for (std::size_t i = 1; i < passed.size(); ++i) CHECK(passed[i].t_s > passed[i - 1].t_s);
}

TEST_CASE("read_samples: the samples of a run that turns out frozen are all passed as frozen",
          "[sensors][reader][faults]") {
  sensors::sim::SensorSimConfig config;
  config.rm3100->fault = {sensors::sim::ChipFault::frozen, 0.1};
  test::FieldBench bench({10.0, -20.0, 40.0}, config);
  sensors::Rm3100Driver driver(bench.bench.bus(), bench.clock);
  driver.initialise();
  std::vector<Passed> passed;
  const auto summary = sensors::read_samples(driver, bench.clock, {30, 0.0},
                                             [&](const sensors::Sample& s, double t_s, const std::string& flag) {
                                               passed.push_back({s, t_s, flag});
                                             });
  REQUIRE(passed.size() == 30);
  CHECK(summary.good + summary.frozen == 30);
  CHECK(summary.frozen > 8);
  CHECK(summary.saturated == 0);
  // Good samples come first and all differ; from the first frozen one on, everything is frozen.
  std::set<std::array<std::int32_t, 3>> good_raw;
  bool frozen_seen = false;
  for (const auto& p : passed) {
    if (p.flag.empty()) {
      CHECK_FALSE(frozen_seen);
      CHECK(good_raw.insert(p.sample.raw_counts).second);
    } else {
      frozen_seen = true;
      CHECK(p.flag.find("frozen") != std::string::npos);
      CHECK(p.sample.raw_counts == passed.back().sample.raw_counts);
    }
  }
  CHECK(static_cast<int>(good_raw.size()) == summary.good);
  CHECK(summary.good >= 5);
}
