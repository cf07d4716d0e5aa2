#pragma once
// A run store filled with data of known truth: a sphere sweep at 50 µT with hold-out points, ambient checks
// and an orbit replay, measured by one sensor ("rm3100") with known K, b and noise.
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

// 300 sweep directions at 50 µT (every 5th a hold-out), 3 ambient checks, 20 orbit points; 5 samples each.
// status complete; `thresholds` is the run_meta JSON.
void fill(store::RunStore& s, const Truth& t, const std::string& thresholds);

}  // namespace hh::test
