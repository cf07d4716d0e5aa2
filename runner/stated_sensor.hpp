// SPDX-License-Identifier: MIT
#pragma once
// What a campaign's simulation configuration states about each sensor a scenario reads, before any chip is
// built: the white noise of one sample per axis at the scenario's settings (the RM3100's cycle count, the
// MMC5983MA's bandwidth and SET/RESET pairs) with its quantisation, and the nominal chip raw = K·B + b (the
// configured mounting, soft and hard iron; where the configuration draws a population per seed, the
// population's mean: identity rotation and shape, the mean hard iron). `harness plan` predicts from these.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "runner/campaign_sim_config.hpp"
#include "scenarios/scenario.hpp"

namespace hh::runner {

struct StatedSensor {
  std::string name;                                          // as the run names it (rm3100, mmc5983)
  Eigen::Vector3d noise_sigma_uT = Eigen::Vector3d::Zero();  // one sample, per axis, 1σ
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Eigen::Vector3d b_uT = Eigen::Vector3d::Zero();
};

// One per scenario sensor, in the scenario's order. hh::InputError for a sensor the configuration does not
// have (present = false).
[[nodiscard]] std::vector<StatedSensor> stated_sensors(const scenarios::Scenario& scenario,
                                                       const CampaignSimConfig& config);

}  // namespace hh::runner
