// SPDX-License-Identifier: MIT
#include "cage/sim/ideal_reference.hpp"

namespace hh::cage::sim {

IdealReference::IdealReference(const SimulatedCage& cage, Clock& clock, double noise_uT, std::uint64_t seed,
                               double sample_interval_s)
    : cage_(cage), clock_(clock), noise_uT_(noise_uT), interval_s_(sample_interval_s), rng_(seed) {}

Eigen::Vector3d IdealReference::sample_uT() {
  clock_.sleep_s(interval_s_);
  Eigen::Vector3d b = cage_.true_field_uT(clock_.now_s());
  for (int k = 0; k < 3; ++k) b(k) += noise_uT_ * gauss_(rng_);
  return b;
}

}  // namespace hh::cage::sim
