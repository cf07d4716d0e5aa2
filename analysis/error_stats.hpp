// SPDX-License-Identifier: MIT
#pragma once
// Error statistics of one quantity over a set of values (samples, set points).
#include <cstddef>
#include <vector>

namespace hh::analysis {

struct ErrorStats {
  std::size_t n = 0;
  double rms = 0, p95 = 0, max = 0, mean = 0;  // p95 and max of |value|
};

[[nodiscard]] ErrorStats error_stats(std::vector<double> values);

}  // namespace hh::analysis
