// SPDX-License-Identifier: MIT
#pragma once
// A high-breakdown start for the robust fit: least median of squares (Rousseeuw 1984, "Least median of
// squares regression", J. Am. Stat. Assoc. 79:871) over random minimal subsets in the manner of RANSAC
// (Fischler & Bolles 1981, Comm. ACM 24:381). First a sphere (4 samples per subset), whose band screens out
// the gross outliers; then the ellipsoid (9 samples, or 6 axis-aligned) drawn from that band. The best
// candidate is the one whose median squared residual over the samples is smallest, so up to half of the
// samples can be arbitrary without moving it: no fit of all the samples is ever made.
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include "calib/algebraic_fit.hpp"
#include "calib/types.hpp"

namespace hh::calib {

struct RobustStart {
  Ellipsoid ellipsoid;               // the least-median candidate, in raw space
  double scale_uT = 0;               // its LMedS scale estimate of the residual
  std::vector<std::uint8_t> inlier;  // per sample: residual within kStartBand scales
  std::size_t n_inliers = 0;
};

// Distance from the sample to the ellipsoid along the ray from its centre (µT): |x−c|·(1 − 1/√q),
// q = (x−c)ᵀ·shape·(x−c). Zero on the surface, the sphere's |x−c| − R for a sphere.
[[nodiscard]] double ray_distance(const Ellipsoid& e, const Eigen::Vector3d& x);

// `axis_aligned` draws 6-sample axis-aligned ellipsoids (the diagonal model), else 9-sample general ones.
// With per-sample magnitudes Hᵢ (µT, one per sample) every sample has its own shell, the one ellipsoid scaled
// by Hᵢ: (x − c)ᵀM(x − c) = S + J·Hᵢ² has one more unknown (5-sample spheres, 7- or 10-sample ellipsoids), so
// that data taken at several magnitudes are not mistaken for outliers; `ellipsoid` is then the median
// magnitude's shell. Deterministic: the subsets come from a fixed pseudo-random sequence. Throws
// CalibrationRefused when no subset gives an ellipsoid.
[[nodiscard]] RobustStart least_median_start(const Samples& raw, bool axis_aligned,
                                             const Eigen::VectorXd* magnitudes_uT = nullptr);

// The pieces the robust vector fit shares (robust_vector_fit.hpp):
// k distinct indices drawn from `pool` into `out` (a partial Fisher–Yates shuffle of `pool`).
void draw_subset(std::mt19937_64& rng, std::vector<std::size_t>& pool, int k, std::size_t* out);
// The samples over which medians are taken: all of them, or kMedianSamples drawn at random.
[[nodiscard]] std::vector<std::size_t> median_subset(std::size_t n, std::mt19937_64& rng);

// Samples within this many LMedS scales of the start are the first inliers (Rousseeuw & Leroy 1987, 2.5).
inline constexpr double kStartBand = 2.5;
// Random subsets tried for the sphere and for the ellipsoid; with 9-sample subsets and 70 % of the band
// good, the chance that none of 500 subsets is all good is 1e-9.
inline constexpr int kSphereTrials = 200;
inline constexpr int kEllipsoidTrials = 500;
// The medians are taken over at most this many samples (drawn once, at random): enough for the median to
// be within a few per cent, whatever N.
inline constexpr Eigen::Index kMedianSamples = 2048;

}  // namespace hh::calib
