// SPDX-License-Identifier: MIT
#pragma once
// The simulator's ideal reference magnetometer: the true field in the cage frame plus white noise, sampled at
// a fixed rate through the Clock. `harness characterize --reference sim` uses it: a perfect magnetometer, so a
// fit against it shows what the characterisation itself can recover.
#include <mutex>
#include <random>

#include "cage/characterization.hpp"
#include "cage/sim/simulated_cage.hpp"

namespace hh::cage::sim {

class IdealReference final : public FieldReference {
 public:
  IdealReference(const SimulatedCage& cage, Clock& clock, double noise_uT, std::uint64_t seed,
                 double sample_interval_s = 0.01);
  [[nodiscard]] std::string name() const override { return "sim (ideal reference)"; }
  [[nodiscard]] Eigen::Vector3d sample_uT() override;

 private:
  const SimulatedCage& cage_;
  Clock& clock_;
  double noise_uT_;
  double interval_s_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
};

}  // namespace hh::cage::sim
