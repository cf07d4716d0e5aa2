// SPDX-License-Identifier: MIT
#pragma once
// A run store filled with data of known truth: a sphere sweep at 50 µT with hold-out points, ambient checks
// and an orbit replay, measured by one sensor ("rm3100") with known K, b and noise.
#include <functional>
#include <string>

#include <Eigen/Core>

#include "store/run_store.hpp"

namespace hh::test {

struct Truth {
  Eigen::Matrix3d K;
  Eigen::Vector3d b;
  double sigma;  // µT per axis
};

[[nodiscard]] Truth sensor_truth();

struct SyntheticOptions {
  // The sweep's commanded magnitude per direction (µT); 50 µT when empty.
  std::function<double(const Eigen::Vector3d& direction)> magnitude;
  // A null step, magnitude steps along (1, 1, 1) at 5 … 100 µT and axis sweeps at ±25 and ±50 µT.
  bool extra_steps = false;
  // run_meta cage_text; its coil matrix must be kCoilMatrix (the currents are recorded through it).
  std::string cage_text;
  // > 0: supplies whose set points lie on the RD6006's 1 mA grid while the current that flows is anywhere
  // within ±0.5 mA of it (the field the sensor sees is that current's), and whose read-backs, recorded on this
  // finer grid (A), measure it.
  double readback_step_A = 0;
};

// The coil matrix the recorded currents are computed with (µT/A).
[[nodiscard]] Eigen::Matrix3d coil_matrix();
// A cage file with that coil matrix, Riden supplies behind polarity relays, and `extra` appended.
[[nodiscard]] std::string cage_text(const std::string& extra = {});

// 300 sweep directions at 50 µT (every 5th a hold-out), 3 ambient checks, 20 orbit points; 5 samples each.
// status complete; `thresholds` is the run_meta JSON.
void fill(store::RunStore& s, const Truth& t, const std::string& thresholds, const SyntheticOptions& options = {});

}  // namespace hh::test
