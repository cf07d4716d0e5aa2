// SPDX-License-Identifier: MIT
// One orbit at 1 s steps (5701 points, 500 km, i = 97.4°) through the whole generator, side by side with its
// two halves measured alone: the geomagnetic model at the same points, and the orbit geometry without it.
//   build/bin/bench_scenarios --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <vector>

#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/MagneticModel.hpp>
#include <benchmark/benchmark.h>

#include "scenarios/orbit.hpp"

namespace {
using namespace hh::scenarios;

const MagneticFieldModel& wmm() {
  static const MagneticFieldModel model = MagneticFieldModel::open();
  return model;
}

OrbitElements orbit() {
  OrbitElements o = OrbitElements::circular(500e3, 97.4, parse_time("2026-03-01T00:00:00Z"));
  o.j2_secular = true;
  return o;
}

void run_generator(benchmark::State& state, const Attitude& attitude) {
  const OrbitElements o = orbit();
  for (auto _ : state) {
    auto samples = generate_orbit_field(o, attitude, wmm(), o.epoch, 5700, 1);
    benchmark::DoNotOptimize(samples.data());
  }
  state.counters["points"] = 5701;
}

void BM_OrbitField_Nadir_5701(benchmark::State& state) { run_generator(state, Attitude::nadir()); }
void BM_OrbitField_Tumble_5701(benchmark::State& state) {
  run_generator(state, Attitude::tumble(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 2, 3)));
}

// GeographicLib's model alone at the orbit's points (no derivatives), as the generator calls it.
void BM_ModelOnly_5701(benchmark::State& state) {
  const OrbitElements o = orbit();
  const auto samples = generate_orbit_field(o, Attitude::inertial(), wmm(), o.epoch, 5700, 1);
  const GeographicLib::MagneticModel& model = wmm().geographiclib_model();
  for (auto _ : state) {
    double sum = 0;
    for (const auto& s : samples) {
      double e = 0, n = 0, u = 0;
      model(s.decimal_year, s.lat_deg, s.lon_deg, s.height_m, e, n, u);
      sum += e + n + u;
    }
    benchmark::DoNotOptimize(sum);
  }
}

// Kepler + J2 + GMST + geodetic conversion alone, without the field.
void BM_GeometryOnly_5701(benchmark::State& state) {
  const OrbitElements o = orbit();
  const GeographicLib::Geocentric& earth = GeographicLib::Geocentric::WGS84();
  for (auto _ : state) {
    double sum = 0;
    for (int i = 0; i <= 5700; ++i) {
      const ModelTime t = time_after(o.epoch, i);
      const OrbitState s = propagate(o, i);
      const Eigen::Vector3d r = Eigen::AngleAxisd(-gmst_rad(t.utc), Eigen::Vector3d::UnitZ()) * s.position_eci_m;
      double lat = 0, lon = 0, h = 0;
      earth.Reverse(r.x(), r.y(), r.z(), lat, lon, h);
      sum += lat + lon + h + t.decimal_year;
    }
    benchmark::DoNotOptimize(sum);
  }
}

BENCHMARK(BM_OrbitField_Nadir_5701)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OrbitField_Tumble_5701)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ModelOnly_5701)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GeometryOnly_5701)->Unit(benchmark::kMillisecond);
}  // namespace
