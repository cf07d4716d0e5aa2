// SPDX-License-Identifier: MIT
#include "cage/sim/true_cage.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

namespace hh::cage::sim {
namespace {
constexpr double walk_node_s = 1.0;
constexpr double deg = std::numbers::pi / 180;

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
}  // namespace

Eigen::Matrix3d draw_coil_matrix(const Eigen::Matrix3d& configured, double sigma_relative, std::mt19937_64& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  return draw_coil_matrix(configured, sigma_relative, rng, gauss);
}

Eigen::Matrix3d draw_coil_matrix(const Eigen::Matrix3d& configured, double sigma_relative, std::mt19937_64& rng,
                                 std::normal_distribution<double>& gauss) {
  const double scale = configured.diagonal().cwiseAbs().mean() * sigma_relative;
  Eigen::Matrix3d m = configured;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) += scale * gauss(rng);
  return m;
}

Eigen::Matrix3d tilt_coil_axes(const Eigen::Matrix3d& matrix, double sigma_deg, std::mt19937_64& rng) {
  std::normal_distribution<double> gauss(0.0, sigma_deg * deg);
  Eigen::Matrix3d out = matrix;
  for (int j = 0; j < 3; ++j) {
    const Eigen::Vector3d axis = matrix.col(j).normalized();
    Eigen::Vector3d u = axis.unitOrthogonal(), v = axis.cross(u);
    // Two statements: the operands of one + are drawn in an order the compiler chooses (GCC v's first, clang
    // u's), which gave one seed two cages. GCC's order is kept, so the seeded cages are those of its builds.
    const double along_v = gauss(rng);
    const double along_u = gauss(rng);
    const Eigen::Vector3d rotation = along_u * u + along_v * v;
    if (rotation.norm() > 0) out.col(j) = Eigen::AngleAxisd(rotation.norm(), rotation.normalized()) * matrix.col(j);
  }
  return out;
}

Eigen::Vector3d draw_ambient_error(double sigma_uT, std::mt19937_64& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  Eigen::Vector3d e;
  for (int k = 0; k < 3; ++k) e(k) = sigma_uT * gauss(rng);
  return e;
}

Eigen::Vector3d axis_angles_deg(const Eigen::Matrix3d& m) {
  auto angle = [&](int a, int b) {
    return std::acos(std::clamp(m.col(a).normalized().dot(m.col(b).normalized()), -1.0, 1.0)) / deg;
  };
  return {angle(0, 1), angle(1, 2), angle(2, 0)};
}

std::vector<SimulatedAmbientStep> draw_ambient_steps(double start_s, double horizon_s, double rate_per_h,
                                                     double sigma_uT, std::mt19937_64& rng) {
  std::vector<SimulatedAmbientStep> steps;
  if (rate_per_h <= 0 || sigma_uT <= 0) return steps;
  std::exponential_distribution<double> wait(rate_per_h / 3600.0);
  for (double t = start_s + wait(rng); t < start_s + horizon_s; t += wait(rng))
    steps.push_back({t, draw_ambient_error(sigma_uT, rng)});
  return steps;
}

RandomWalk::RandomWalk(double sigma_uT_per_sqrt_h, double start_s, std::uint64_t seed)
    : step_sigma_(sigma_uT_per_sqrt_h * std::sqrt(walk_node_s / 3600.0)), start_s_(start_s), rng_(seed) {
  nodes_.push_back(Eigen::Vector3d::Zero());
}

Eigen::Vector3d RandomWalk::at(double t_s) const {
  if (step_sigma_ <= 0) return Eigen::Vector3d::Zero();
  const double x = std::max(0.0, (t_s - start_s_) / walk_node_s);
  const auto i = static_cast<std::size_t>(x);
  std::lock_guard lock(mutex_);
  std::normal_distribution<double> gauss(0.0, step_sigma_);
  while (nodes_.size() < i + 2) {
    Eigen::Vector3d next = nodes_.back();
    for (int k = 0; k < 3; ++k) next(k) += gauss(rng_);
    nodes_.push_back(next);
  }
  const double f = x - static_cast<double>(i);
  return (1 - f) * nodes_[i] + f * nodes_[i + 1];
}

double hashed_gauss(std::uint64_t key, std::int64_t bin) {
  const std::uint64_t h1 = splitmix64(key ^ splitmix64(static_cast<std::uint64_t>(bin)));
  const std::uint64_t h2 = splitmix64(h1);
  const double u1 = (static_cast<double>(h1 >> 11) + 0.5) / 9007199254740992.0;
  const double u2 = static_cast<double>(h2 >> 11) / 9007199254740992.0;
  return std::sqrt(-2 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2);
}

}  // namespace hh::cage::sim
