// SPDX-License-Identifier: MIT
#pragma once
// The draws that make a simulated cage differ from its configuration, one function per effect so the sigmas
// can come from wherever the uncertainty is stated (the simulation profile today, the cage configuration's
// own uncertainty section when it has one), plus the ambient's random processes.
#include <mutex>
#include <random>
#include <vector>

#include <Eigen/Core>

namespace hh::cage::sim {

// Configured matrix + N(0, σ) per element, σ = sigma_relative × the mean |diagonal|.
[[nodiscard]] Eigen::Matrix3d draw_coil_matrix(const Eigen::Matrix3d& configured, double sigma_relative,
                                               std::mt19937_64& rng);
// The same with the caller's distribution (it caches a deviate between calls: the caller's later draws depend
// on sharing it).
[[nodiscard]] Eigen::Matrix3d draw_coil_matrix(const Eigen::Matrix3d& configured, double sigma_relative,
                                               std::mt19937_64& rng, std::normal_distribution<double>& gauss);
// Each column (a coil pair's field direction) tilted by a random small rotation: its two components
// perpendicular to the column are N(0, sigma_deg) each. Magnitudes are kept.
[[nodiscard]] Eigen::Matrix3d tilt_coil_axes(const Eigen::Matrix3d& matrix, double sigma_deg, std::mt19937_64& rng);
// An ambient error N(0, sigma_uT) per component.
[[nodiscard]] Eigen::Vector3d draw_ambient_error(double sigma_uT, std::mt19937_64& rng);
// Angles (degrees) between the coil axes of a matrix: [XY, YZ, ZX]; 90 each for an orthogonal cage.
[[nodiscard]] Eigen::Vector3d axis_angles_deg(const Eigen::Matrix3d& matrix);

// A step the simulator puts into the true ambient (what the analysis finds between ambient checks is
// analysis::DetectedAmbientStep).
struct SimulatedAmbientStep {
  double t_s = 0;  // Clock time
  Eigen::Vector3d delta_uT = Eigen::Vector3d::Zero();
};
// Steps of a Poisson process (rate per hour) from start_s to start_s + horizon_s, each N(0, sigma_uT) per
// component: a car parked by the lab, a lift stopping at the floor.
[[nodiscard]] std::vector<SimulatedAmbientStep> draw_ambient_steps(double start_s, double horizon_s,
                                                                   double rate_per_h, double sigma_uT,
                                                                   std::mt19937_64& rng);

// A three-axis random walk with diffusion sigma_uT_per_sqrt_h (the σ of the change over one hour), sampled
// on a 1 s grid and interpolated linearly, extended on demand from its own generator (thread-safe).
class RandomWalk {
 public:
  RandomWalk(double sigma_uT_per_sqrt_h, double start_s, std::uint64_t seed);
  [[nodiscard]] Eigen::Vector3d at(double t_s) const;
  [[nodiscard]] bool enabled() const { return step_sigma_ > 0; }

 private:
  double step_sigma_ = 0;  // per node
  double start_s_ = 0;
  mutable std::mutex mutex_;
  mutable std::mt19937_64 rng_;
  mutable std::vector<Eigen::Vector3d> nodes_;
};

// A deterministic N(0, 1) deviate for (key, time bin): the same instant reads the same noise however often it
// is evaluated, from whichever thread.
[[nodiscard]] double hashed_gauss(std::uint64_t key, std::int64_t bin);

}  // namespace hh::cage::sim
