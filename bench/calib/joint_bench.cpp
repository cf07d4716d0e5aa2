// SPDX-License-Identifier: MIT
// The joint fit of cage and sensors against a scalar reference (calib/joint_fit.hpp), beside the fits it replaces
// in a run with a reference: the vector fit and the known-magnitude fit of one sensor on the same dwell means.
//   BM_JointFit/<set points>/<sensors>   the whole fit: drift degree and terms chosen, noise model, budget lines
//   BM_JointFitFixed/<set points>/<sensors>  the same with the degree and terms given (one fit, as a refit costs)
//   BM_VectorFitDwells/<set points>      calib::fit_vector on one sensor's dwell means
//   BM_KnownMagnitudeDwells/<set points>  calib::calibrate with each dwell held to the reference's |B|
#include <map>
#include <utility>

#include <benchmark/benchmark.h>

#include "calib/calibrate.hpp"
#include "calib/joint_fit.hpp"
#include "calib/vector_fit.hpp"
#include "joint_synthetic.hpp"

using namespace hh::calib;

namespace {

// A campaign the size of scenarios/validation-reference.toml's fit set (its hold-out points left out): sphere
// directions, magnitude steps, axis sweeps, orbit-like fields and ambient checks every 50.
struct Case {
  test::JointTruth truth;
  test::JointCampaign campaign;
};

const Case& campaign(int setpoints, int sensors) {
  static std::map<std::pair<int, int>, Case> cache;
  const auto key = std::make_pair(setpoints, sensors);
  auto it = cache.find(key);
  if (it == cache.end()) {
    Case c;
    c.truth = test::default_joint_truth(1, sensors);
    c.truth.sensors[0].k2 = Eigen::Vector3d(-1.25e-5, 1.25e-5, -1.25e-5);
    c.truth.sensors[0].k3 = Eigen::Vector3d(-6e-8, 6e-8, 6e-8);
    if (sensors > 1) {
      c.truth.sensors[1].temperature = true;
      c.truth.sensors[1].alpha = Eigen::Vector3d(-1e-4, 2.4e-4, -9e-5);
    }
    test::JointDesign d;
    d.random_fields = setpoints / 8;
    d.sphere = setpoints - d.random_fields - 21 - setpoints / 50;
    d.ambient_every = 50;
    c.campaign = test::make_joint_campaign(c.truth, d, 2);
    it = cache.emplace(key, std::move(c)).first;
  }
  return it->second;
}

void joint_bench(benchmark::State& state, bool fixed) {
  const Case& c = campaign(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  JointOptions o = test::joint_options_for(c.truth);
  if (fixed) {
    o.drift_degree = 2;
    o.quadratic = o.cubic = TermChoice::fitted;
  }
  for (auto _ : state) benchmark::DoNotOptimize(fit_joint(c.campaign.setpoints, c.campaign.sensors, o));
  state.counters["setpoints"] = static_cast<double>(c.campaign.setpoints.size());
}

// One sensor's dwell means against the commanded fields of the configured cage, and the reference's |B|.
struct Dwells {
  Samples raw, commanded;
  Eigen::VectorXd magnitude;
};
Dwells dwells(const Case& c) {
  Dwells d;
  std::vector<int> idx;
  for (std::size_t k = 0; k < c.campaign.setpoints.size(); ++k)
    if (c.campaign.setpoints[k].reference_uT && c.campaign.sensors[0].dwells[k]) idx.push_back(int(k));
  d.raw.resize(3, Eigen::Index(idx.size()));
  d.commanded.resize(3, Eigen::Index(idx.size()));
  d.magnitude.resize(Eigen::Index(idx.size()));
  for (std::size_t i = 0; i < idx.size(); ++i) {
    const auto& sp = c.campaign.setpoints[std::size_t(idx[i])];
    d.raw.col(Eigen::Index(i)) = c.campaign.sensors[0].dwells[std::size_t(idx[i])]->mean_uT;
    d.commanded.col(Eigen::Index(i)) = c.truth.configured_C * sp.currents_A + c.truth.configured_A_uT;
    d.magnitude(Eigen::Index(i)) = *sp.reference_uT;
  }
  return d;
}

void vector_bench(benchmark::State& state) {
  const Dwells d = dwells(campaign(static_cast<int>(state.range(0)), 1));
  for (auto _ : state) benchmark::DoNotOptimize(fit_vector(d.raw, d.commanded));
}

void known_magnitude_bench(benchmark::State& state) {
  const Dwells d = dwells(campaign(static_cast<int>(state.range(0)), 1));
  CalibrationOptions o;
  o.compute_coverage = false;
  for (auto _ : state) benchmark::DoNotOptimize(calibrate(d.raw, d.magnitude, o));
}

}  // namespace

BENCHMARK_CAPTURE(joint_bench, whole, false)
    ->Args({200, 1})
    ->Args({733, 1})
    ->Args({733, 2})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(joint_bench, fixed, true)->Args({733, 2})->Unit(benchmark::kMillisecond);
BENCHMARK(vector_bench)->Arg(733)->Unit(benchmark::kMillisecond);
BENCHMARK(known_magnitude_bench)->Arg(733)->Unit(benchmark::kMillisecond);
