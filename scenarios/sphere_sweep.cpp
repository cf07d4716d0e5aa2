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

std::vector<int> low_slew_order(const std::vector<Eigen::Vector3d>& d) {
  const auto n = d.size();
  std::vector<int> order;
  if (n == 0) return order;
  std::vector<bool> used(n, false);
  std::size_t current = 0;
  for (std::size_t i = 1; i < n; ++i)
    if (d[i].z() > d[current].z()) current = i;
  for (std::size_t step = 0; step < n; ++step) {
    used[current] = true;
    order.push_back(static_cast<int>(current));
    double best = std::numeric_limits<double>::infinity();
    std::size_t next = current;
    for (std::size_t j = 0; j < n; ++j) {
      if (used[j]) continue;
      const double dist = (d[j] - d[current]).squaredNorm();
      if (dist < best) {
        best = dist;
        next = j;
      }
    }
    current = next;
  }
  return order;
}

}  // namespace hh::scenarios
