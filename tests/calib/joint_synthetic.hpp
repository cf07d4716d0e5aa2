// SPDX-License-Identifier: MIT
#pragma once
// Synthetic campaigns for the joint fit, generated from a truth the test knows: a cage whose true coil matrix,
// ambient (with a drift) and supply offsets per polarity differ from its configuration, a scalar reference, and
// sensors y = g(K·B + b)·(1 + α·ΔT) + β·ΔT with white noise per sample and a constant per dwell (optionally
// correlated over neighbouring set points).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "calib/joint_fit.hpp"

namespace hh::calib::test {

struct JointSensorTruth {
  std::string name = "s";
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Eigen::Vector3d b_uT = Eigen::Vector3d::Zero();
  Eigen::Vector3d k2 = Eigen::Vector3d::Zero(), k3 = Eigen::Vector3d::Zero();
  Eigen::Vector3d alpha = Eigen::Vector3d::Zero(), beta_uT = Eigen::Vector3d::Zero();
  bool temperature = false;          // the dwells carry the board temperature
  double noise_uT = 0.015;           // white, per sample and axis
  double per_dwell_uT = 0;           // a constant per dwell and axis
  double per_dwell_correlation = 0;  // AR(1) coefficient of that constant over consecutive set points
  // 1/f noise of level h (spectrum h/f, µT²) per axis over 1/flicker_horizon_s … flicker_high_hz
  // (calib/noise_model.hpp), sampled at the set points' instants.
  double flicker_uT2 = 0;
  double flicker_horizon_s = 86400, flicker_high_hz = 1.0;
  int samples = 10;
};

struct JointTruth {
  Eigen::Matrix3d C = Eigen::Matrix3d::Identity();             // true, µT/A
  Eigen::Matrix3d configured_C = Eigen::Matrix3d::Identity();  // what the harness is told
  Eigen::Vector3d A0_uT = Eigen::Vector3d::Zero();
  Eigen::Vector3d configured_A_uT = Eigen::Vector3d::Zero();
  Eigen::Vector3d drift_uT_per_s = Eigen::Vector3d::Zero();   // linear ambient drift
  Eigen::Vector3d drift_uT_per_s2 = Eigen::Vector3d::Zero();  // and a quadratic one
  std::array<std::array<double, 2>, 3> offsets_A{};           // [axis][positive, negative]
  double reference_sigma_uT = 2e-4;
  double reference_per_dwell_uT = 0;
  // A random walk of the ambient (σ of the change over one second, per component), seen alike by the reference
  // and every sensor: the lab's field wandering, which no drift polynomial follows.
  double ambient_walk_uT_per_sqrt_s = 0;
  std::vector<JointSensorTruth> sensors;
};

struct JointDesign {
  int sphere = 200;  // directions at sphere_uT (Fibonacci order: pole to pole)
  double sphere_uT = 40;
  bool magnitude_steps = true;  // 5 … 100 µT along (1, 1, 1)
  bool axis_sweeps = true;      // ±25, ±50 µT on each axis
  int random_fields = 60;       // 20 … 60 µT in random directions
  int ambient_every = 25;       // coils off
  double dt_s = 1.6;            // between set points
  bool z_axis_idle = false;     // never drive z (a design that cannot determine C's third column)
};

struct JointCampaign {
  std::vector<JointSetpoint> setpoints;
  std::vector<JointSensor> sensors;
  std::vector<Eigen::Vector3d> true_field_uT;  // per set point
};

// The realistic default: a 1 m cage 0.3 % off its configuration, 0.5 mA offsets, one sensor like an RM3100
// (2 % gains, 0.3 % cross terms, a 2° mounting, µT hard iron).
[[nodiscard]] JointTruth default_joint_truth(std::uint64_t seed, int sensors = 1);

// The currents come from the configured cage (quantised to 1 mA); `seed` draws every noise.
[[nodiscard]] JointCampaign make_joint_campaign(const JointTruth& truth, const JointDesign& design,
                                                std::uint64_t seed);

// Options as the analysis would set them for this truth.
[[nodiscard]] JointOptions joint_options_for(const JointTruth& truth);

// The truth's invariants as the fit reports them: intrinsic vectors per sensor and the coil shape.
[[nodiscard]] Eigen::Matrix<double, 9, 1> true_intrinsics(const JointSensorTruth& s);

}  // namespace hh::calib::test
