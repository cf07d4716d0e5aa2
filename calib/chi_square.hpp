// SPDX-License-Identifier: MIT
#pragma once
// The chi-square tail probability for the adequacy test. Written here (≈40 lines, tested against SciPy)
// because calib may depend only on Eigen and Qhull.
namespace hh::calib {

// Regularised upper incomplete gamma function Q(a, x) = Γ(a, x)/Γ(a), a > 0, x >= 0.
[[nodiscard]] double gamma_q(double a, double x);

// P(X >= chi2) for X ~ χ²(dof).
[[nodiscard]] inline double chi_square_upper_tail(double chi2, double dof) { return gamma_q(dof / 2, chi2 / 2); }

}  // namespace hh::calib
