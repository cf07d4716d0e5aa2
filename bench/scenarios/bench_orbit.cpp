// SPDX-License-Identifier: MIT
// One orbit at 1 s steps (5701 points, 500 km, i = 97.4°) through the whole generator, side by side with its
// two halves measured alone: the geomagnetic model at the same points, and the orbit geometry without it; and
// the same from a TLE (SGP4, near-Earth) and a GTO TLE (SDP4's deep-space terms), the propagators alone.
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

// Sun-synchronous (near-Earth SGP4) and GTO (deep-space SDP4) element sets of
// tests/scenarios/independent/cubesats.tle.
const Tle& sso() {
  static const Tle t = parse_tle("1 99901U 24061ZZ  25200.25173611  .00002451  00000-0  12874-3 0  9993",
                                 "2 99901  97.4521 281.3310 0012135 143.2207 216.9810 15.18974432 60127");
  return t;
}
const Tle& gto() {
  static const Tle t = parse_tle("1 99904U 24122ZZ  25120.40212963  .00000312  00000-0  21544-3 0  9994",
                                 "2 99904  27.0231  98.7612 7301234 178.0420   5.3391  2.26314567 14566");
  return t;
}

void BM_OrbitField_Sgp4_Nadir_5701(benchmark::State& state) {
  const OrbitPropagator o(sso());
  for (auto _ : state) {
    auto samples = generate_orbit_field(o, Attitude::nadir(), wmm(), o.epoch(), 5700, 1);
    benchmark::DoNotOptimize(samples.data());
  }
}

// The propagators alone over 5701 s: Kepler + J2, SGP4, SDP4 (a GTO: lunar-solar terms, no resonance).
void BM_Propagate_Kepler_5701(benchmark::State& state) {
  const OrbitElements o = orbit();
  for (auto _ : state)
    for (int i = 0; i <= 5700; ++i) benchmark::DoNotOptimize(propagate(o, i));
}
void BM_Propagate_Sgp4_5701(benchmark::State& state) {
  const Sgp4 s(sso());
  for (auto _ : state)
    for (int i = 0; i <= 5700; ++i) benchmark::DoNotOptimize(s.at(i / 60.0));
}
void BM_Propagate_Sdp4_5701(benchmark::State& state) {
  const Sgp4 s(gto());
  for (auto _ : state)
    for (int i = 0; i <= 5700; ++i) benchmark::DoNotOptimize(s.at(i / 60.0));
}

BENCHMARK(BM_OrbitField_Nadir_5701)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OrbitField_Sgp4_Nadir_5701)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Propagate_Kepler_5701)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Propagate_Sgp4_5701)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Propagate_Sdp4_5701)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OrbitField_Tumble_5701)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ModelOnly_5701)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GeometryOnly_5701)->Unit(benchmark::kMillisecond);
}  // namespace
