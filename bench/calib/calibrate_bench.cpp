// SPDX-License-Identifier: MIT
// Google Benchmark for the calibration core. Run: build/bin/bench_calib [--benchmark_filter=...]
//   BM_Calibrate/<model>/<N>  whole calibrate() including the coverage hull (runs in parallel with the fit)
//   BM_Fit/<model>/<N>        the same without coverage; robust_full: with --robust (and the coverage)
//   BM_Hull/<options>/<N>     the bare Qhull hull of the raw points, per candidate option string
//   BM_ReadCsv/<N>            harness's CSV reader on an N-row file in /tmp
//   BM_HullOfFile             the library's hull of $HARNESS_BENCH_CSV (used by whole_process.py)
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>

#include <benchmark/benchmark.h>
#include <libqhullcpp/Qhull.h>

#include "calib/calibrate.hpp"
#include "calib/coverage.hpp"
#include "calib_io/samples_csv.hpp"
#include "synthetic.hpp"

using namespace hh::calib;

namespace {

const Samples& samples(int n) {
  static std::map<int, Samples> cache;
  auto it = cache.find(n);
  if (it == cache.end())
    it = cache.emplace(n, test::make_raw(test::uniform_directions(n, 1), test::cross_coupled_truth(), 2)).first;
  return it->second;
}

void calibrate_bench(benchmark::State& state, Model model, bool coverage, bool robust = false) {
  const Samples& raw = samples(static_cast<int>(state.range(0)));
  CalibrationOptions o;
  o.model = model;
  o.compute_coverage = coverage;
  o.robust = robust;
  for (auto _ : state) benchmark::DoNotOptimize(calibrate(raw, o));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void hull_bench(benchmark::State& state, const char* options) {
  const Samples& raw = samples(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    orgQhull::Qhull qhull;
    qhull.runQhull("", 3, static_cast<int>(raw.cols()), raw.data(), options);
    benchmark::DoNotOptimize(qhull.volume());
  }
}

void read_csv_bench(benchmark::State& state) {
  const Samples& raw = samples(static_cast<int>(state.range(0)));
  const std::string file = "/tmp/bench_calib_" + std::to_string(state.range(0)) + ".csv";
  {
    std::FILE* f = std::fopen(file.c_str(), "w");
    std::fprintf(f, "x,y,z\n");
    for (Eigen::Index i = 0; i < raw.cols(); ++i)
      std::fprintf(f, "%.6f,%.6f,%.6f\n", raw(0, i), raw(1, i), raw(2, i));
    std::fclose(f);
  }
  for (auto _ : state) benchmark::DoNotOptimize(hh::calib_io::read_samples_csv(file));
  std::remove(file.c_str());
}

// The bare hull of the points in $HARNESS_BENCH_CSV, one Qhull run (the library's options) in a fresh process,
// as one `harness calibrate` does it: the floor for whole_process.py. (A warm, repeated hull is faster: on
// this VM much of a first run is page faults of Qhull's fresh memory.)
void BM_HullOfFile(benchmark::State& state) {
  const char* file = std::getenv("HARNESS_BENCH_CSV");
  if (!file) {
    state.SkipWithError("set HARNESS_BENCH_CSV to a samples CSV");
    return;
  }
  const Samples raw = hh::calib_io::read_samples_csv(file).raw;
  for (auto _ : state) {
    orgQhull::Qhull qhull;
    qhull.runQhull("", 3, static_cast<int>(raw.cols()), raw.data(), kQhullOptions);
    benchmark::DoNotOptimize(qhull.volume());
  }
}

void sizes(benchmark::internal::Benchmark* b) {
  for (int n : {1000, 10000, 100000, 1000000}) b->Arg(n);
  b->Unit(benchmark::kMillisecond)->UseRealTime();
}

}  // namespace

BENCHMARK_CAPTURE(calibrate_bench, diagonal, Model::diagonal, true)->Apply(sizes);
BENCHMARK_CAPTURE(calibrate_bench, full, Model::full, true)->Apply(sizes);
BENCHMARK_CAPTURE(calibrate_bench, auto, Model::automatic, true) -> Apply(sizes);
BENCHMARK_CAPTURE(calibrate_bench, fit_only_full, Model::full, false)->Apply(sizes);
BENCHMARK_CAPTURE(calibrate_bench, robust_full, Model::full, true, true)->Apply(sizes);
BENCHMARK_CAPTURE(hull_bench, default, "")->Apply(sizes);
BENCHMARK_CAPTURE(hull_bench, Qt, "Qt")->Apply(sizes);
BENCHMARK_CAPTURE(hull_bench, FA, "FA")->Apply(sizes);
BENCHMARK_CAPTURE(hull_bench, Qx, "Qx")->Apply(sizes);
BENCHMARK(BM_HullOfFile)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK(read_csv_bench)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
