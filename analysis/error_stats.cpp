// SPDX-License-Identifier: MIT
#include "analysis/error_stats.hpp"

#include <algorithm>
#include <cmath>

namespace hh::analysis {

ErrorStats error_stats(std::vector<double> values) {
  ErrorStats s;
  s.n = values.size();
  if (values.empty()) return s;
  double sum = 0, sum2 = 0;
  for (double v : values) {
    sum += v;
    sum2 += v * v;
  }
  s.mean = sum / static_cast<double>(s.n);
  s.rms = std::sqrt(sum2 / static_cast<double>(s.n));
  for (double& v : values) v = std::abs(v);
  std::sort(values.begin(), values.end());
  s.max = values.back();
  s.p95 =
      values[std::min(values.size() - 1, static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(s.n))) - 1)];
  return s;
}

}  // namespace hh::analysis
