// SPDX-License-Identifier: MIT
#pragma once
// On-board disturbances: the satellite's own currents (magnetorquers, heaters, radio) add a bias to every
// reading, linear in each current (Springmann & Cutler, attitude-independent calibration with time-varying
// bias, RAX). The model, per raw axis, is
//
//   raw = K·B + b + Σⱼ mⱼ·iⱼ + Σⱼ rⱼ·sⱼ
//
// with mⱼ the coupling of channel j (µT/A, the sensor's raw frame) and rⱼ the remanent bias a magnetised core
// leaves when its current returns to zero: sⱼ = ±1 (the sign of channel j's last current that was on) while
// channel j is off after having been on, and 0 otherwise. Linear least squares on [B, 1, i, s]: the three raw
// axes are independent regressions on one design, so the covariance of each axis' parameters is σ²(XᵀX)⁻¹.
// Linearity in the current is tested by adding iⱼ² and iⱼ³ to the design (the even and odd deviations: an
// offset in the driver, a core that saturates): Δχ² = (RSS_linear − RSS_extended)/σ², χ² with 3·2 degrees of
// freedom when the noise σ is known (an approximation with the residual estimate when it is not).
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "calib/types.hpp"
#include "calib/vector_fit.hpp"

namespace hh::calib {

struct DisturbanceInput {
  std::vector<std::string> names;  // one per channel, for messages and results
  Eigen::MatrixXd current_A;       // channels x N, the samples in time order (the remanence state follows it)
  // Fit rⱼ (needs samples with the channel off after it was on).
  bool fit_remanence = true;
  // A channel is off when |i| is at most this (A); default 1 % of the channel's largest |i|.
  std::optional<double> zero_tolerance_A;
  // Known per-axis noise of the raw samples (µT): the covariance and the χ² use it; otherwise the residual
  // variance of each axis.
  std::optional<double> noise_sigma_uT;
};

struct DisturbanceChannel {
  std::string name;
  Eigen::Vector3d coupling_uT_per_A = Eigen::Vector3d::Zero();  // mⱼ, raw frame
  Eigen::Vector3d sigma_coupling_uT_per_A = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance_coupling = Eigen::Matrix3d::Zero();  // (µT/A)², the axes' blocks
  std::optional<Eigen::Vector3d> remanence_uT;                    // rⱼ: after a positive current, µT
  Eigen::Vector3d sigma_remanence_uT = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance_remanence = Eigen::Matrix3d::Zero();
  double zero_tolerance_A = 0;                                // |i| at most this counted as off
  double max_current_A = 0;                                   // largest |i| seen
  Eigen::Vector3d field_at_max_uT = Eigen::Vector3d::Zero();  // mⱼ·max|i|, raw frame
  // The linearity test: χ² of adding iⱼ², iⱼ³ (dof 6), and P(χ² ≥ observed). Empty when the channel has
  // fewer than four distinct levels (a cubic is then not determined).
  std::optional<double> linearity_chi2;
  int linearity_dof = 0;
  std::optional<double> linearity_chi2_p;
};

struct DisturbanceFit {
  // The joint fit's calibration (K, b, Kc, bc, their σ, the mounting rotation); with given K, b: those, σ 0.
  VectorCalibration calibration;
  bool calibration_given = false;
  std::vector<DisturbanceChannel> channels;
  double noise_sigma_uT = 0;  // the noise the σ assume (given, or the RMS of the per-axis estimates)
  bool noise_given = false;
  Eigen::Vector3d residual_rms_uT = Eigen::Vector3d::Zero();  // per raw axis, of the linear model
  std::optional<double> chi2_p;                               // the whole model's adequacy, with a given noise
  std::size_t n_samples = 0;
  std::vector<std::string> warnings;
};

// The remanence state sⱼ of every channel and sample (channels x N): ±1 while off after having been on,
// 0 otherwise. `zero_tolerance_A` per channel.
[[nodiscard]] Eigen::MatrixXd remanence_state(const Eigen::MatrixXd& current_A,
                                              const Eigen::VectorXd& zero_tolerance_A);
// The tolerances DisturbanceInput defines (given, or 1 % of each channel's largest |i|).
[[nodiscard]] Eigen::VectorXd zero_tolerances(const DisturbanceInput& input);

// K, b and the couplings together, against each sample's reference field B (3 x N, µT). Throws
// CalibrationRefused when the fields do not span three dimensions, a channel's current does not vary or
// follows another's or the field, or a value is not finite; std::invalid_argument on mismatched sizes.
[[nodiscard]] DisturbanceFit fit_vector_with_disturbances(const Samples& raw, const Samples& reference,
                                                          const DisturbanceInput& input);

// The couplings alone with K and b known (a calibration made with the channels off): raw − K·B − b regressed
// on [i, s]. Their σ leave out the uncertainty of K and b.
[[nodiscard]] DisturbanceFit fit_disturbances_given(const Samples& raw, const Samples& reference,
                                                    const Eigen::Matrix3d& K, const Eigen::Vector3d& b,
                                                    const DisturbanceInput& input);

// raw − Σⱼ mⱼ·iⱼ − Σⱼ rⱼ·sⱼ: the readings the sensor would give with the channels off. current_A in the
// order of fit.channels; `state` the remanence state (remanence_state), or empty to leave remanence in.
[[nodiscard]] Samples remove_disturbances(const Samples& raw, const DisturbanceFit& fit,
                                          const Eigen::MatrixXd& current_A, const Eigen::MatrixXd& state);

}  // namespace hh::calib
