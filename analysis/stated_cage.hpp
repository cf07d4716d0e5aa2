// SPDX-License-Identifier: MIT
#pragma once
// The cage as the run was told it (run_meta "cage_text"): the configured coil matrix, the supplies' current
// steps and polarity method, and the cage's stated uncertainty, the optional `[uncertainty]` table:
//   matrix_sigma_uT_per_A = [[xx, xy, xz], [yx, yy, yz], [zx, zy, zz]]   (1σ per element, µT/A)
//   or matrix_relative_sigma = r or [rx, ry, rz]   (σ(C(k, j)) = r_j·|C(:, j)|)
//   ambient_sigma_uT = [x, y, z]                    (1σ, µT)
//   current_gain_sigma_relative = g or [gx, gy, gz] (optional, relative)
//   current_offset_sigma_A = o or [ox, oy, oz]      (optional, A)
//   current_polarity_offset_sigma_A = p or [px, py, pz] (optional, A: the negative polarity's own offset)
//   source = "what the statement rests on"
// Malformed values are refused with the file, line and key (hh::InputError).
#include <array>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "analysis/run_record.hpp"
#include "common/toml_config.hpp"
#include "metrology/budget.hpp"
#include "metrology/currents.hpp"

namespace hh::analysis {

struct StatedUncertainty {
  Eigen::Matrix3d matrix_sigma_uT_per_A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d ambient_sigma_uT = Eigen::Vector3d::Zero();
  Eigen::Vector3d current_gain_sigma = Eigen::Vector3d::Zero();
  Eigen::Vector3d current_offset_sigma_A = Eigen::Vector3d::Zero();
  Eigen::Vector3d current_polarity_offset_sigma_A = Eigen::Vector3d::Zero();
  std::string source;
};

struct StatedCage {
  Eigen::Matrix3d coil_uT_per_A = Eigen::Matrix3d::Identity();
  std::array<metrology::SupplyAxis, 3> supplies{};  // steps of the set point and read-back registers
  bool offset_follows_polarity = false;             // polarity relays: the supply's offset flips with the sign
  std::optional<StatedUncertainty> uncertainty;
};

// std::nullopt when the run recorded no cage text or its text has no coil matrix.
[[nodiscard]] std::optional<StatedCage> stated_cage(const RunRecord& run);
// The same from a cage file's text (`harness plan`, before any run exists); `file` names it in errors.
[[nodiscard]] std::optional<StatedCage> stated_cage_of_text(const std::string& text, const std::string& file);
// The `[uncertainty]` table against the coil matrix C (exposed for tests).
[[nodiscard]] StatedUncertainty parse_stated_uncertainty(const TomlSection& table, const Eigen::Matrix3d& C);

}  // namespace hh::analysis
