#include "calib/robust_scale.hpp"

#include <algorithm>
#include <vector>

namespace hh::calib {

double median(const Eigen::VectorXd& values) {
  std::vector<double> v(values.data(), values.data() + values.size());
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  const double upper = *mid;
  const double lower = *std::max_element(v.begin(), mid);
  return 0.5 * (lower + upper);
}

double mad_sigma(const Eigen::VectorXd& residuals) {
  const double m = median(residuals);
  return 1.4826 * median((residuals.array() - m).abs().matrix());
}

}  // namespace hh::calib
