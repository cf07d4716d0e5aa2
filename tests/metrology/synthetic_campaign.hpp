// SPDX-License-Identifier: MIT
#pragma once
// A simulated cage campaign whose cage truth is drawn from its stated uncertainty: the chip reads
// raw = K·B_true + b + noise with B_true = C_true·I_true + A_true + drift, while the fit knows only the
// configured C, A and the set-point currents.
#include <random>

#include "metrology/budget.hpp"

namespace hh::metrology::test {

struct CampaignDesign {
  int directions = 60;
  double magnitude_uT = 50;
  double noise_uT = 0.01;        // 1σ of each dwell mean, per axis
  double current_step_A = 1e-3;  // set-point resolution: the currents are rounded to it
  int points_per_interval = 10;  // ambient checks every so many set points
};

struct SyntheticCampaign {
  CampaignPoints points;  // what the harness knows
  FitParams chip;         // the chip's calibration against the true field
  Eigen::Matrix3d K_chip;
  Eigen::Vector3d b_chip;
};

// The configured cage used by the tests: near-orthogonal coils of about 100 µT/A, an ambient of ~46 µT.
[[nodiscard]] Eigen::Matrix3d configured_coil_matrix();
[[nodiscard]] Eigen::Vector3d configured_ambient();
// A chip with a 1.5 degree mounting rotation, a few per cent of scale and soft iron, and ~12 µT of offset.
[[nodiscard]] Eigen::Matrix3d chip_K();
[[nodiscard]] Eigen::Vector3d chip_b();

// The true cage and supply errors are drawn from `stated` (normal; resolution uniform; drift per interval).
[[nodiscard]] SyntheticCampaign make_campaign(std::mt19937_64& rng, const CageUncertainty& stated,
                                              const CampaignDesign& design = {});

// The vector fit of calib/vector_fit.hpp as a FitFunction.
[[nodiscard]] FitFunction vector_fit_function();

}  // namespace hh::metrology::test
