// SPDX-License-Identifier: MIT
#include "scenarios/sphere_sweep.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace hh::scenarios {

std::vector<Eigen::Vector3d> fibonacci_lattice(int n) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(static_cast<std::size_t>(n));
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    out.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
  }
  return out;
}

std::vector<bool> holdout_mask(int n, double fraction) {
  std::vector<bool> mask(static_cast<std::size_t>(n), false);
  const int count = static_cast<int>(std::lround(fraction * n));
  // Point k of the hold-out set sits at lattice index floor((k + ½)·n/count): evenly along the spiral.
  for (int k = 0; k < count; ++k)
    mask[static_cast<std::size_t>(std::min(n - 1, static_cast<int>((k + 0.5) * n / count)))] = true;
  return mask;
}

namespace {

// Greedy nearest neighbour over the points in `subset`, from `start` (an index into d).
std::vector<int> greedy_tour(const std::vector<Eigen::Vector3d>& d, std::vector<int> subset, int start) {
  std::vector<int> order;
  std::vector<bool> used(subset.size(), false);
  Eigen::Vector3d here = d[static_cast<std::size_t>(start)];
  for (std::size_t step = 0; step < subset.size(); ++step) {
    double best = std::numeric_limits<double>::infinity();
    std::size_t next = 0;
    for (std::size_t j = 0; j < subset.size(); ++j) {
      if (used[j]) continue;
      const double dist = (d[static_cast<std::size_t>(subset[j])] - here).squaredNorm();
      if (dist < best) {
        best = dist;
        next = j;
      }
    }
    used[next] = true;
    order.push_back(subset[next]);
    here = d[static_cast<std::size_t>(subset[next])];
  }
  return order;
}

}  // namespace

std::vector<int> low_slew_order(const std::vector<Eigen::Vector3d>& d, int passes) {
  const int n = static_cast<int>(d.size());
  if (n == 0) return {};
  if (passes > 2) {
    // Point i goes to pass i mod passes: every passes-th point along the spiral, itself spread over the sphere
    // (the golden ratio, the lattice's own azimuth step, would cut it into wedges instead).
    std::vector<std::vector<int>> subset(static_cast<std::size_t>(passes));
    for (int i = 0; i < n; ++i) subset[static_cast<std::size_t>(i % passes)].push_back(i);
    std::vector<int> order;
    for (const auto& s : subset) {
      if (s.empty()) continue;
      // Each pass starts at its point nearest to where the last one ended (the north pole for the first).
      const Eigen::Vector3d from = order.empty() ? Eigen::Vector3d::UnitZ() : d[std::size_t(order.back())];
      int start = s.front();
      for (const int i : s)
        if ((d[std::size_t(i)] - from).squaredNorm() < (d[std::size_t(start)] - from).squaredNorm()) start = i;
      const std::vector<int> tour = greedy_tour(d, s, start);
      order.insert(order.end(), tour.begin(), tour.end());
    }
    return order;
  }
  // Two interleaved halves of the lattice (even and odd indices, each itself spread over the sphere): down
  // from the north pole through one, back up through the other. A slow linear drift of the ambient then
  // meets every direction once early and once late and cancels out of the fitted scales and offsets,
  // where a single pole-to-pole pass would tie it to the z axis.
  std::vector<int> even, odd;
  for (int i = 0; i < n; ++i) (i % 2 ? odd : even).push_back(i);
  std::vector<int> order = greedy_tour(d, even, 0);
  const std::vector<int> back = greedy_tour(d, odd, order.back());
  order.insert(order.end(), back.begin(), back.end());
  return order;
}

}  // namespace hh::scenarios
