// SPDX-License-Identifier: MIT
#pragma once
// m += w·j·jᵀ on the upper triangle only, for the small fixed-size normal matrices accumulated once per
// sample. (Eigen's selfadjointView().rankUpdate() goes through its general product kernel and costs ~50x
// more at these sizes; see bench_calib.)
#include <Eigen/Core>

namespace hh::calib {

template <int P>
inline void add_outer_upper(Eigen::Matrix<double, P, P>& m, const Eigen::Matrix<double, P, 1>& j, double w = 1.0) {
  for (int c = 0; c < P; ++c) {
    const double wj = w * j[c];
    for (int r = 0; r <= c; ++r) m(r, c) += wj * j[r];
  }
}

// The full symmetric matrix from its upper triangle.
template <int P>
[[nodiscard]] inline Eigen::Matrix<double, P, P> symmetric_from_upper(const Eigen::Matrix<double, P, P>& m) {
  return m.template selfadjointView<Eigen::Upper>();
}

}  // namespace hh::calib
