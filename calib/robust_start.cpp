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

std::optional<Ellipsoid> sphere_through(const Samples& raw, const Frame& f, const std::size_t* idx) {
  Eigen::Matrix4d a;
  Eigen::Vector4d y;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d u = (raw.col(static_cast<Eigen::Index>(idx[k])) - f.centre) / f.scale;
    a.row(k) << u.x(), u.y(), u.z(), 1.0;
    y[k] = -u.squaredNorm();
  }
  const Eigen::PartialPivLU<Eigen::Matrix4d> lu(a);
  if (!(std::abs(lu.determinant()) > 1e-12)) return std::nullopt;
  const Eigen::Vector4d p = lu.solve(y);
  const Eigen::Vector3d c = -p.head<3>() / 2;
  const double r2 = c.squaredNorm() - p[3];
  if (!(r2 > 0) || !p.allFinite()) return std::nullopt;
  Ellipsoid e;
  e.centre = f.centre + f.scale * c;
  e.shape = Eigen::Matrix3d::Identity() / (r2 * f.scale * f.scale);
  return e;
}

// The quadric x² + A y² + B z² + C xy + D xz + E yz + F x + G y + H z + I = 0 (or its axis-aligned part)
// through the subset, when it is an ellipsoid.
template <int P>
std::optional<Ellipsoid> ellipsoid_through(const Samples& raw, const Frame& f, const std::size_t* idx) {
  Eigen::Matrix<double, P, P> a;
  Eigen::Matrix<double, P, 1> y;
  for (int k = 0; k < P; ++k) {
    const Eigen::Vector3d u = (raw.col(static_cast<Eigen::Index>(idx[k])) - f.centre) / f.scale;
    if constexpr (P == 9) {
      a.row(k) << u.y() * u.y(), u.z() * u.z(), u.x() * u.y(), u.x() * u.z(), u.y() * u.z(), u.x(), u.y(), u.z(), 1.0;
    } else {
      a.row(k) << u.y() * u.y(), u.z() * u.z(), u.x(), u.y(), u.z(), 1.0;
    }
    y[k] = -u.x() * u.x();
  }
  const Eigen::PartialPivLU<Eigen::Matrix<double, P, P>> lu(a);
  if (!(std::abs(lu.determinant()) > 1e-14)) return std::nullopt;
  const Eigen::Matrix<double, P, 1> p = lu.solve(y);
  if (!p.allFinite()) return std::nullopt;
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  Eigen::Vector3d n;
  if constexpr (P == 9) {
    M << 1.0, p[2] / 2, p[3] / 2, p[2] / 2, p[0], p[4] / 2, p[3] / 2, p[4] / 2, p[1];
    n << p[5] / 2, p[6] / 2, p[7] / 2;
  } else {
    M.diagonal() << 1.0, p[0], p[1];
    n << p[2] / 2, p[3] / 2, p[4] / 2;
  }
  const double I = p[P - 1];
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(M, Eigen::EigenvaluesOnly);
  if (!(eig.eigenvalues().minCoeff() > 0)) return std::nullopt;
  const Eigen::Vector3d c = -M.ldlt().solve(n);
  const double S = -n.dot(c) - I;
  if (!(S > 0)) return std::nullopt;
  Ellipsoid e;
  e.centre = f.centre + f.scale * c;
  e.shape = M / (S * f.scale * f.scale);
  return e;
}

struct Scored {
  Ellipsoid ellipsoid;
  double median_r2 = std::numeric_limits<double>::infinity();
};

template <typename Candidate>
Scored least_median(const Samples& raw, const std::vector<std::size_t>& evaluate, std::vector<std::size_t> pool,
                    int subset, int trials, std::mt19937_64& rng, Candidate candidate) {
  Scored best;
  Eigen::VectorXd r2(static_cast<Eigen::Index>(evaluate.size()));
  std::size_t idx[9];
  for (int t = 0; t < trials; ++t) {
    draw_subset(rng, pool, subset, idx);
    const std::optional<Ellipsoid> e = candidate(idx);
    if (!e) continue;
    for (std::size_t k = 0; k < evaluate.size(); ++k) {
      const double d = ray_distance(*e, raw.col(static_cast<Eigen::Index>(evaluate[k])));
      r2[static_cast<Eigen::Index>(k)] = d * d;
    }
    const double m = median_in_place(r2);
    if (m < best.median_r2) best = {*e, m};
  }
  if (!std::isfinite(best.median_r2))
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

RobustStart least_median_start(const Samples& raw, bool axis_aligned) {
  const auto n = static_cast<std::size_t>(raw.cols());
  const Frame f = robust_frame(raw);
  std::mt19937_64 rng(0x4c4d6564u);  // fixed: the same data always give the same start

  std::vector<std::size_t> all(n);
  for (std::size_t i = 0; i < n; ++i) all[i] = i;
  const std::vector<std::size_t> evaluate = median_subset(n, rng);

  const Scored sphere = least_median(raw, evaluate, all, 4, kSphereTrials, rng,
                                     [&](const std::size_t* idx) { return sphere_through(raw, f, idx); });
  const double sphere_band = kStartBand * lmeds_scale(sphere.median_r2, evaluate.size(), 4);
  std::vector<std::size_t> band;
  for (std::size_t i = 0; i < n; ++i)
    if (std::abs(ray_distance(sphere.ellipsoid, raw.col(static_cast<Eigen::Index>(i)))) <= sphere_band)
      band.push_back(i);
  const int subset = axis_aligned ? 6 : 9;
  if (band.size() < static_cast<std::size_t>(4 * subset)) band = all;

  const Scored best = axis_aligned
                          ? least_median(raw, evaluate, band, 6, kEllipsoidTrials, rng,
                                         [&](const std::size_t* idx) { return ellipsoid_through<6>(raw, f, idx); })
                          : least_median(raw, evaluate, band, 9, kEllipsoidTrials, rng,
                                         [&](const std::size_t* idx) { return ellipsoid_through<9>(raw, f, idx); });

  RobustStart out;
  out.ellipsoid = best.ellipsoid;
  out.scale_uT = std::max(lmeds_scale(best.median_r2, evaluate.size(), subset), 1e-12 * f.scale);
  out.inlier.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    out.inlier[i] =
        std::abs(ray_distance(best.ellipsoid, raw.col(static_cast<Eigen::Index>(i)))) <= kStartBand * out.scale_uT;
    out.n_inliers += out.inlier[i];
  }
  return out;
}

}  // namespace hh::calib
