// SPDX-License-Identifier: MIT
#include "calib/robust_start.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "calib/errors.hpp"
#include "calib/robust_scale.hpp"

namespace hh::calib {
namespace {

// Coordinates u = (x − centre)/scale for the small solves, from medians so that outliers do not set them.
struct Frame {
  Eigen::Vector3d centre;
  double scale;
};

Frame robust_frame(const Samples& raw) {
  Frame f;
  for (int a = 0; a < 3; ++a) f.centre[a] = median(raw.row(a).transpose());
  f.scale = median((raw.colwise() - f.centre).colwise().norm().transpose());
  if (!(f.scale > 0)) throw CalibrationRefused("robust fit: most samples are identical");
  return f;
}

// A candidate from a minimal subset, in raw coordinates: sample i should lie on
// (x − centre)ᵀ·shape·(x − centre) = level + level_per_w·wᵢ, where wᵢ = (Hᵢ/H_median)² for per-sample
// magnitudes Hᵢ (the shells of one ellipsoid scaled by each sample's field) and level_per_w = 0 otherwise.
struct Shell {
  Eigen::Vector3d centre;
  Eigen::Matrix3d shape;
  double level = 1;
  double level_per_w = 0;
};

// Distance along the ray from the centre to sample i's shell (µT); far away where the candidate has no shell.
double shell_distance(const Shell& e, const Eigen::Vector3d& x, double w) {
  const Eigen::Vector3d d = x - e.centre;
  const double q = d.dot(e.shape * d);
  const double level = e.level + e.level_per_w * w;
  const double len = d.norm();
  if (!(q > 0) || !(level > 0)) return 1e30;
  return len - len * std::sqrt(level / q);
}

// The frame's solution mapped back to raw coordinates: x = centre + scale·u.
Shell in_raw(const Frame& f, const Eigen::Vector3d& c, const Eigen::Matrix3d& M, double level, double level_per_w) {
  return {f.centre + f.scale * c, M / (f.scale * f.scale), level, level_per_w};
}

// |u − c|² = level (+ level_per_w·w): 4 samples, or 5 with per-sample magnitudes.
template <bool W>
std::optional<Shell> sphere_through(const Samples& raw, const Eigen::VectorXd* w, const Frame& f,
                                    const std::size_t* idx) {
  constexpr int P = W ? 5 : 4;
  Eigen::Matrix<double, P, P> a;
  Eigen::Matrix<double, P, 1> y;
  for (int k = 0; k < P; ++k) {
    const auto i = static_cast<Eigen::Index>(idx[k]);
    const Eigen::Vector3d u = (raw.col(i) - f.centre) / f.scale;
    if constexpr (W) {
      a.row(k) << u.x(), u.y(), u.z(), -(*w)[i], 1.0;
    } else {
      a.row(k) << u.x(), u.y(), u.z(), 1.0;
    }
    y[k] = -u.squaredNorm();
  }
  const Eigen::PartialPivLU<Eigen::Matrix<double, P, P>> lu(a);
  if (!(std::abs(lu.determinant()) > 1e-12)) return std::nullopt;
  const Eigen::Matrix<double, P, 1> p = lu.solve(y);
  if (!p.allFinite()) return std::nullopt;
  const Eigen::Vector3d c = -p.template head<3>() / 2;
  const double level = c.squaredNorm() - p[P - 1];
  const double per_w = W ? p[3] : 0.0;
  if (W ? !(per_w > 0) : !(level > 0)) return std::nullopt;
  return in_raw(f, c, Eigen::Matrix3d::Identity(), level, per_w);
}

// The quadric x² + A y² + B z² + C xy + D xz + E yz + F x + G y + H z + I = J·w (or its axis-aligned part; J
// only with per-sample magnitudes) through the subset, when its quadratic form is positive definite.
template <int Q, bool W>
std::optional<Shell> ellipsoid_through(const Samples& raw, const Eigen::VectorXd* w, const Frame& f,
                                       const std::size_t* idx) {
  constexpr int P = Q + (W ? 1 : 0);
  Eigen::Matrix<double, P, P> a;
  Eigen::Matrix<double, P, 1> y;
  for (int k = 0; k < P; ++k) {
    const auto i = static_cast<Eigen::Index>(idx[k]);
    const Eigen::Vector3d u = (raw.col(i) - f.centre) / f.scale;
    if constexpr (Q == 9) {
      a.row(k).template head<9>() << u.y() * u.y(), u.z() * u.z(), u.x() * u.y(), u.x() * u.z(), u.y() * u.z(), u.x(),
          u.y(), u.z(), 1.0;
    } else {
      a.row(k).template head<6>() << u.y() * u.y(), u.z() * u.z(), u.x(), u.y(), u.z(), 1.0;
    }
    if constexpr (W) a(k, Q) = -(*w)[i];
    y[k] = -u.x() * u.x();
  }
  const Eigen::PartialPivLU<Eigen::Matrix<double, P, P>> lu(a);
  if (!(std::abs(lu.determinant()) > 1e-14)) return std::nullopt;
  const Eigen::Matrix<double, P, 1> p = lu.solve(y);
  if (!p.allFinite()) return std::nullopt;
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  Eigen::Vector3d n;
  if constexpr (Q == 9) {
    M << 1.0, p[2] / 2, p[3] / 2, p[2] / 2, p[0], p[4] / 2, p[3] / 2, p[4] / 2, p[1];
    n << p[5] / 2, p[6] / 2, p[7] / 2;
  } else {
    M.diagonal() << 1.0, p[0], p[1];
    n << p[2] / 2, p[3] / 2, p[4] / 2;
  }
  const double I = p[Q - 1];
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(M, Eigen::EigenvaluesOnly);
  if (!(eig.eigenvalues().minCoeff() > 0)) return std::nullopt;
  const Eigen::Vector3d c = -M.ldlt().solve(n);
  // (u − c)ᵀM(u − c) = S + J·w with S = −nᵀc − I.
  const double S = -n.dot(c) - I;
  const double J = W ? p[Q] : 0.0;
  if (W ? !(J > 0) : !(S > 0)) return std::nullopt;
  return in_raw(f, c, M, S, J);
}

struct Scored {
  Shell shell;
  double median_r2 = std::numeric_limits<double>::infinity();
};

double weight(const Eigen::VectorXd* w, std::size_t i) { return w ? (*w)[static_cast<Eigen::Index>(i)] : 0.0; }

template <typename Candidate>
Scored least_median(const Samples& raw, const Eigen::VectorXd* w, const std::vector<std::size_t>& evaluate,
                    std::vector<std::size_t> pool, int subset, int trials, std::mt19937_64& rng,
                    Candidate candidate) {
  Scored best;
  Eigen::VectorXd r2(static_cast<Eigen::Index>(evaluate.size()));
  std::size_t idx[10];
  for (int t = 0; t < trials; ++t) {
    draw_subset(rng, pool, subset, idx);
    const std::optional<Shell> e = candidate(idx);
    if (!e) continue;
    for (std::size_t k = 0; k < evaluate.size(); ++k) {
      const double d = shell_distance(*e, raw.col(static_cast<Eigen::Index>(evaluate[k])), weight(w, evaluate[k]));
      r2[static_cast<Eigen::Index>(k)] = d * d;
    }
    const double m = median_in_place(r2);
    if (m < best.median_r2) best = {*e, m};
  }
  if (!std::isfinite(best.median_r2) || best.median_r2 > 1e50)
    throw CalibrationRefused("robust fit: no subset of the samples lies on an ellipsoid");
  return best;
}

// Rousseeuw's scale estimate from the least median of squares, with his small-sample correction.
double lmeds_scale(double median_r2, std::size_t n, int subset) {
  return 1.4826 * (1.0 + 5.0 / std::max(1.0, static_cast<double>(n) - subset)) * std::sqrt(median_r2);
}

}  // namespace

void draw_subset(std::mt19937_64& rng, std::vector<std::size_t>& pool, int k, std::size_t* out) {
  for (int j = 0; j < k; ++j) {
    std::uniform_int_distribution<std::size_t> pick(static_cast<std::size_t>(j), pool.size() - 1);
    std::swap(pool[static_cast<std::size_t>(j)], pool[pick(rng)]);
    out[j] = pool[static_cast<std::size_t>(j)];
  }
}

std::vector<std::size_t> median_subset(std::size_t n, std::mt19937_64& rng) {
  std::vector<std::size_t> all(n);
  for (std::size_t i = 0; i < n; ++i) all[i] = i;
  if (n <= static_cast<std::size_t>(kMedianSamples)) return all;
  std::vector<std::size_t> evaluate(static_cast<std::size_t>(kMedianSamples));
  draw_subset(rng, all, static_cast<int>(kMedianSamples), evaluate.data());
  return evaluate;
}

double ray_distance(const Ellipsoid& e, const Eigen::Vector3d& x) {
  const Eigen::Vector3d d = x - e.centre;
  const double q = d.dot(e.shape * d);
  const double len = d.norm();
  if (!(q > 0)) return -1.0 / std::sqrt(e.shape.diagonal().maxCoeff());
  return len - len / std::sqrt(q);
}

RobustStart least_median_start(const Samples& raw, bool axis_aligned, const Eigen::VectorXd* magnitudes_uT) {
  const auto n = static_cast<std::size_t>(raw.cols());
  const Frame f = robust_frame(raw);
  std::mt19937_64 rng(0x4c4d6564u);  // fixed: the same data always give the same start
  // Per-sample magnitudes enter as w = (H/H_median)², so that the small solves stay well conditioned.
  Eigen::VectorXd w_values;
  const Eigen::VectorXd* w = nullptr;
  if (magnitudes_uT) {
    if (magnitudes_uT->size() != raw.cols())
      throw std::invalid_argument("least_median_start: one magnitude per sample is needed");
    w_values = (*magnitudes_uT / median(*magnitudes_uT)).array().square().matrix();
    w = &w_values;
  }

  std::vector<std::size_t> all(n);
  for (std::size_t i = 0; i < n; ++i) all[i] = i;
  const std::vector<std::size_t> evaluate = median_subset(n, rng);

  const int sphere_subset = w ? 5 : 4;
  const Scored sphere = w ? least_median(raw, w, evaluate, all, 5, kSphereTrials, rng,
                                         [&](const std::size_t* idx) { return sphere_through<true>(raw, w, f, idx); })
                          : least_median(raw, w, evaluate, all, 4, kSphereTrials, rng, [&](const std::size_t* idx) {
                              return sphere_through<false>(raw, w, f, idx);
                            });
  const double sphere_band = kStartBand * lmeds_scale(sphere.median_r2, evaluate.size(), sphere_subset);
  std::vector<std::size_t> band;
  for (std::size_t i = 0; i < n; ++i)
    if (std::abs(shell_distance(sphere.shell, raw.col(static_cast<Eigen::Index>(i)), weight(w, i))) <= sphere_band)
      band.push_back(i);
  const int subset = (axis_aligned ? 6 : 9) + (w ? 1 : 0);
  if (band.size() < static_cast<std::size_t>(4 * subset)) band = all;

  auto ellipsoid = [&]<int Q, bool W>() {
    return least_median(raw, w, evaluate, band, Q + (W ? 1 : 0), kEllipsoidTrials, rng,
                        [&](const std::size_t* idx) { return ellipsoid_through<Q, W>(raw, w, f, idx); });
  };
  const Scored best = axis_aligned ? (w ? ellipsoid.operator()<6, true>() : ellipsoid.operator()<6, false>())
                                   : (w ? ellipsoid.operator()<9, true>() : ellipsoid.operator()<9, false>());

  RobustStart out;
  // The shell of the median magnitude (w = 1), or the one ellipsoid.
  const double level = best.shell.level + best.shell.level_per_w * (w ? 1.0 : 0.0);
  out.ellipsoid.centre = best.shell.centre;
  out.ellipsoid.shape = best.shell.shape / level;
  out.scale_uT = std::max(lmeds_scale(best.median_r2, evaluate.size(), subset), 1e-12 * f.scale);
  out.inlier.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    out.inlier[i] = std::abs(shell_distance(best.shell, raw.col(static_cast<Eigen::Index>(i)), weight(w, i))) <=
                    kStartBand * out.scale_uT;
    out.n_inliers += out.inlier[i];
  }
  return out;
}

}  // namespace hh::calib
