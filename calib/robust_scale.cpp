#include "calib/robust_scale.hpp"

#include <algorithm>
#include <vector>

namespace hh::calib {

double median_in_place(Eigen::VectorXd& values) {
  if (values.size() == 0) return 0.0;
  double* begin = values.data();
  double* end = begin + values.size();
  double* mid = begin + values.size() / 2;
  std::nth_element(begin, mid, end);
  if (values.size() % 2 == 1) return *mid;
  return 0.5 * (*std::max_element(begin, mid) + *mid);
}

double median(const Eigen::VectorXd& values) {
  Eigen::VectorXd copy = values;
  return median_in_place(copy);
}

double mad_sigma(const Eigen::VectorXd& residuals) {
  const double m = median(residuals);
  Eigen::VectorXd deviations = (residuals.array() - m).abs().matrix();
  return 1.4826 * median_in_place(deviations);
}

}  // namespace hh::calib
