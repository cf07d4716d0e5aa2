// SPDX-License-Identifier: MIT
#include "calib/dipole_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "calib/central_difference.hpp"
#include "calib/chi_square.hpp"
#include "calib/disturbance_fit.hpp"
#include "calib/errors.hpp"

namespace hh::calib {
namespace {

constexpr double kMu0Over4PiUt = 0.1;  // µ0/4π in µT·m³/(A·m²)
constexpr int kStarts = 24;            // grid points refined
constexpr int kMaxIterations = 200;

using Params = Eigen::Matrix<double, 6, 1>;  // (μ, p)

Eigen::Matrix3d dipole_matrix(const Eigen::Vector3d& u) {
  const double r = u.norm();
  const Eigen::Vector3d h = u / r;
  return kMu0Over4PiUt * (3.0 * h * h.transpose() - Eigen::Matrix3d::Identity()) / (r * r * r);
}

struct Problem {
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Matrix3d> whiten;  // L⁻¹ of each covariance
  std::vector<Eigen::Vector3d> y;       // whitened observations

  Eigen::VectorXd residual(const Params& t) const {
    Eigen::VectorXd r(3 * static_cast<Eigen::Index>(positions.size()));
    for (std::size_t s = 0; s < positions.size(); ++s)
      r.segment<3>(3 * static_cast<Eigen::Index>(s)) =
          y[s] - whiten[s] * dipole_matrix(positions[s] - t.tail<3>()) * t.head<3>();
    return r;
  }
  // The best μ for a position, and its χ².
  std::pair<Eigen::Vector3d, double> moment_at(const Eigen::Vector3d& p) const {
    const auto n = static_cast<Eigen::Index>(positions.size());
    Eigen::MatrixXd A(3 * n, 3);
    Eigen::VectorXd b(3 * n);
    for (Eigen::Index s = 0; s < n; ++s) {
      const auto k = static_cast<std::size_t>(s);
      A.middleRows<3>(3 * s) = whiten[k] * dipole_matrix(positions[k] - p);
      b.segment<3>(3 * s) = y[k];
    }
    const Eigen::Vector3d mu = (A.transpose() * A).ldlt().solve(A.transpose() * b);
    return {mu, (b - A * mu).squaredNorm()};
  }
};

bool inside(const Eigen::Vector3d& p, const DipoleSearch& box) {
  return (p.array() >= box.min_m.array()).all() && (p.array() <= box.max_m.array()).all();
}

double nearest_sensor(const Problem& pr, const Eigen::Vector3d& p) {
  double d = std::numeric_limits<double>::infinity();
  for (const auto& s : pr.positions) d = std::min(d, (s - p).norm());
  return d;
}

struct Refined {
  Params t;
  double chi2;
  Eigen::MatrixXd J;
  int iterations;
};

Refined levenberg_marquardt(const Problem& pr, Params t) {
  auto f = [&pr](const Params& x) { return pr.residual(x); };
  Eigen::VectorXd r = f(t);
  double chi2 = r.squaredNorm(), lambda = 1e-3;
  int it = 0;
  Eigen::MatrixXd J = central_jacobian(f, t, 1e-7, 1e-3);
  for (; it < kMaxIterations && chi2 > 1e-26; ++it) {
    const Eigen::MatrixXd JtJ = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < 30 && !improved; ++tries) {
      Eigen::MatrixXd A = JtJ;
      A.diagonal() += lambda * JtJ.diagonal().cwiseMax(1e-30);
      const Params step = -A.ldlt().solve(g);
      const Params next = t + step;
      if (!next.allFinite()) {
        lambda *= 10;
        continue;
      }
      const Eigen::VectorXd rn = f(next);
      const double c = rn.squaredNorm();
      if (c < chi2) {
        const bool converged = step.norm() < 1e-13 * (1 + t.norm()) || chi2 - c < 1e-15 * chi2;
        t = next;
        r = rn;
        chi2 = c;
        lambda = std::max(lambda / 10, 1e-12);
        improved = true;
        J = central_jacobian(f, t, 1e-7, 1e-3);
        if (converged) return {t, chi2, J, it + 1};
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
  }
  return {t, chi2, J, it};
}

}  // namespace

Eigen::Vector3d dipole_field_uT(const Eigen::Vector3d& moment_Am2, const Eigen::Vector3d& u_m) {
  return dipole_matrix(u_m) * moment_Am2;
}

DipoleObservation observation_in_body_frame(const std::string& sensor, const Eigen::Vector3d& position_m,
                                            const DisturbanceChannel& channel, const Eigen::Matrix3d& Kc) {
  DipoleObservation o;
  o.sensor = sensor;
  o.position_m = position_m;
  o.field_uT_per_A = Kc * channel.coupling_uT_per_A;
  o.covariance = Kc * channel.covariance_coupling * Kc.transpose();
  return o;
}

DipoleFit fit_dipole(const std::vector<DipoleObservation>& observations, const DipoleSearch& search) {
  if (observations.size() < 2)
    throw CalibrationRefused("the dipole needs the channel's field at two sensors at least (6 unknowns)");
  Problem pr;
  for (const auto& o : observations) {
    if (!o.position_m.allFinite() || !o.field_uT_per_A.allFinite() || !o.covariance.allFinite())
      throw CalibrationRefused("the dipole fit got a non-finite value for sensor " + o.sensor);
    const Eigen::LLT<Eigen::Matrix3d> llt(o.covariance);
    if (llt.info() != Eigen::Success || !(llt.matrixL().toDenseMatrix().diagonal().minCoeff() > 0))
      throw CalibrationRefused("the covariance of sensor " + o.sensor + "'s field is not positive definite");
    for (const auto& p : pr.positions)
      if ((p - o.position_m).norm() < 1e-6)
        throw CalibrationRefused("two sensors at one position do not locate a dipole (sensor " + o.sensor + ")");
    const Eigen::Matrix3d Linv = llt.matrixL().toDenseMatrix().inverse();
    pr.positions.push_back(o.position_m);
    pr.whiten.push_back(Linv);
    pr.y.push_back(Linv * o.field_uT_per_A);
  }
  if (!(search.max_m.array() > search.min_m.array()).all() || search.steps_per_axis < 2)
    throw std::invalid_argument("the dipole's search box is empty");

  // The grid: χ² of the best moment at each position.
  std::vector<std::pair<double, Eigen::Vector3d>> grid;
  const int n = search.steps_per_axis;
  const Eigen::Vector3d step = (search.max_m - search.min_m) / (n - 1);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Eigen::Vector3d p = search.min_m + step.cwiseProduct(Eigen::Vector3d(i, j, k));
        if (nearest_sensor(pr, p) < search.min_distance_m) continue;
        grid.emplace_back(pr.moment_at(p).second, p);
      }
  const auto starts = std::min<std::size_t>(grid.size(), kStarts);
  std::partial_sort(grid.begin(), grid.begin() + static_cast<std::ptrdiff_t>(starts), grid.end(),
                    [](const auto& a, const auto& b) { return a.first < b.first; });

  std::vector<Refined> found;
  for (std::size_t s = 0; s < starts; ++s) {
    Params t;
    t << pr.moment_at(grid[s].second).first, grid[s].second;
    Refined r = levenberg_marquardt(pr, t);
    if (std::isfinite(r.chi2) && inside(r.t.tail<3>(), search) &&
        nearest_sensor(pr, r.t.tail<3>()) >= search.min_distance_m)
      found.push_back(std::move(r));
  }
  if (found.empty()) throw CalibrationRefused("no dipole position inside the search box explains the fields");
  std::sort(found.begin(), found.end(), [](const Refined& a, const Refined& b) { return a.chi2 < b.chi2; });

  const Refined& best = found.front();
  DipoleFit fit;
  fit.moment_Am2_per_A = best.t.head<3>();
  fit.position_m = best.t.tail<3>();
  fit.chi2 = best.chi2;
  fit.iterations = best.iterations;
  fit.dof = 3 * static_cast<int>(observations.size()) - 6;
  if (fit.dof > 0) fit.chi2_p = chi_square_upper_tail(fit.chi2, fit.dof);
  const Eigen::Matrix<double, 6, 6> JtJ = best.J.transpose() * best.J;
  const Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>> lu(JtJ);
  if (!lu.isInvertible())
    throw CalibrationRefused("the dipole's moment and position are not determined by these sensors");
  fit.covariance = lu.inverse();
  const Params sd = fit.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  fit.sigma_moment_Am2_per_A = sd.head<3>();
  fit.sigma_position_m = sd.tail<3>();
  // Distinct solutions as good as the best (a position more than 1 % of the box apart).
  const double apart = 0.01 * (search.max_m - search.min_m).norm();
  for (const auto& r : found) {
    const Eigen::Vector3d p = r.t.tail<3>();
    if (std::any_of(fit.alternatives.begin(), fit.alternatives.end(),
                    [&](const auto& q) { return (q.position_m - p).norm() < apart; }))
      continue;
    fit.alternatives.push_back({r.t.head<3>(), p, r.chi2});
    if (r.chi2 <= best.chi2 + 1.0) ++fit.solutions;
  }
  return fit;
}

}  // namespace hh::calib
