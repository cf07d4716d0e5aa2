// SPDX-License-Identifier: MIT
#pragma once
// Synthetic magnetometer data with known truth: raw = K·(H·d) + b + noise for unit field directions d.
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "calib/types.hpp"

namespace hh::calib::test {

// Unit directions.
[[nodiscard]] Samples fibonacci_directions(int n);
[[nodiscard]] Samples uniform_directions(int n, std::uint64_t seed);
// A hand rotation: the sensor's orientation performs a random walk (steps of `step_deg` about random axes),
// seen from the sensor the fixed field direction wanders over the sphere.
[[nodiscard]] Samples random_walk_directions(int n, double step_deg, std::uint64_t seed);
// Uniform directions with the cap of half-angle `cap_deg` around +z left empty.
[[nodiscard]] Samples directions_missing_cap(int n, double cap_deg, std::uint64_t seed);
// Rotation about the z axis only, the field at `elevation_deg` above the xy plane: a circle on the sphere.
[[nodiscard]] Samples rotation_about_z(int n, double elevation_deg);

struct Truth {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double H = 50.0;      // µT
  double sigma = 0.05;  // µT per axis
};

// raw = K·(H·d) + b + N(0, σ²) per axis.
[[nodiscard]] Samples make_raw(const Samples& directions, const Truth& truth, std::uint64_t seed);

// Adds `fraction` gross outliers: spikes of magnitude uniform in [lo, hi] µT in random directions.
// Returns the indices that were spiked.
std::vector<std::size_t> add_spikes(Samples& raw, double fraction, double lo_uT, double hi_uT, std::uint64_t seed);

// Adds `fraction` spikes drawn per axis from N(0, sigma²) µT (an electrical spike on each axis).
std::vector<std::size_t> add_axis_spikes(Samples& raw, double fraction, double sigma_uT, std::uint64_t seed);
// Replaces `count` runs of `length` consecutive samples (apart from each other) by what a loose connector
// gives: alternately all axes read 0 and every axis stuck at +`stuck_uT`. Returns the indices replaced.
std::vector<std::size_t> add_bursts(Samples& raw, int count, int length, double stuck_uT, std::uint64_t seed);

// The calibration a symmetric-Kc fit should find for this truth, in the convention H0 = mean semi-axis:
// Kc ∝ (K⁻ᵀK⁻¹)^(1/2) (the mounting rotation is invisible to a magnitude fit), bc = −Kc·b.
struct SymmetricCalibration {
  Eigen::Matrix3d Kc;
  Eigen::Vector3d bc;
  double H0;
};
[[nodiscard]] SymmetricCalibration symmetric_truth(const Truth& truth);

// The RMS radial residual that raw noise σ gives through the result: σ·RMS|Kcᵀuᵢ|.
[[nodiscard]] double radial_noise_sigma(const Samples& raw, const CalibrationResult& r, double sigma);

// A rotation of `angle_deg` about `axis`.
[[nodiscard]] Eigen::Matrix3d rotation(const Eigen::Vector3d& axis, double angle_deg);
// `raw` without the samples numbered in `drop` (the inliers of a robust fit).
[[nodiscard]] Samples without(const Samples& raw, const std::vector<std::size_t>& drop);
// The vector-fit tests' sensor: a mild soft iron behind a 5° mounting rotation.
[[nodiscard]] Eigen::Matrix3d mounted_K();

// The case on the slide of the published method (Hu et al. 2019, as used by UNLP for USAT-1): K = diag(1.1, 1.5,
// 0.8), b = (1.2, −0.9, 1.4) µT.
[[nodiscard]] Truth hu2019_slide_truth();
// Soft iron with 0.8 % cross-coupling and a 4° misalignment on top of axis gains near 1.
[[nodiscard]] Truth cross_coupled_truth();

// Theory for an isotropic sample set (N directions uniform on the sphere, per-axis noise σ, magnitude H):
// offsets σ·√(3/N); axis scales (known magnitude) (σ/H)·√(6/N).
[[nodiscard]] double offset_sigma_theory(double sigma, int n);
[[nodiscard]] double scale_sigma_theory(double sigma, double H, int n);

// Default options with the given model.
[[nodiscard]] CalibrationOptions with_model(Model model);

// Singular values of a 3x3 matrix, descending.
[[nodiscard]] Eigen::Vector3d singular_values(const Eigen::Matrix3d& m);

}  // namespace hh::calib::test
