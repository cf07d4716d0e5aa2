// SPDX-License-Identifier: MIT
#pragma once
// The cage's stated uncertainty (the `[uncertainty]` table of the cage configuration): how well the coil
// matrix, the ambient field and the supplies' currents are known, and on what basis (a characterisation run,
// a certificate). Standard uncertainties (1σ) in the sense of the GUM (JCGM 100:2008). The layers above carry
// it into every calibration parameter; a cage without the table is analysed relative to its configuration.
#include <optional>
#include <string>

#include <Eigen/Core>

#include "common/toml_config.hpp"

namespace hh::cage {

struct CageUncertainty {
  // σ of each element of the coil matrix C (µT/A, B = C·I + ambient). Given per element, or derived from a
  // relative figure per coil axis: σ(C(k, j)) = r_j·|C(:, j)| (a coil constant known to r_j and an axis
  // direction known to r_j rad).
  Eigen::Matrix3d matrix_sigma_uT_per_A = Eigen::Matrix3d::Zero();
  std::optional<Eigen::Vector3d> matrix_relative_sigma;  // r per axis, when written that way
  Eigen::Vector3d ambient_sigma_uT = Eigen::Vector3d::Zero();
  // Each supply's output current I_true = I_set·(1 + g) + o, with g and o of these σ per axis. Zero when the
  // coil matrix was characterised against the set currents (the gain is then inside C) and the table says so.
  Eigen::Vector3d current_gain_sigma_relative = Eigen::Vector3d::Zero();
  Eigen::Vector3d current_offset_sigma_A = Eigen::Vector3d::Zero();
  // A further offset p that only the negative polarity carries (I_true = I_set·(1 + g) + o + p for I_set < 0):
  // relay contacts, wiring, a bipolar supply's zero that differs by direction. It does not cancel between the
  // polarities as o does in a symmetric sweep, so it biases the scale and the offset of a fit.
  Eigen::Vector3d current_polarity_offset_sigma_A = Eigen::Vector3d::Zero();
  std::string source;  // what the statement rests on
  std::string where;   // "FILE:LINE" of the table, for messages

  // Covariance of vec(C) in row-major order (C(0,0), C(0,1), ..., C(2,2)), (µT/A)²; the elements independent.
  [[nodiscard]] Eigen::Matrix<double, 9, 9> coil_matrix_covariance() const;
  // Covariance of the ambient (µT²), the axes independent.
  [[nodiscard]] Eigen::Matrix3d ambient_covariance() const;
  // Covariance of a single current I (A²) per axis.
  [[nodiscard]] Eigen::Vector3d current_variance_A2(const Eigen::Vector3d& currents_A) const;
  // Covariance (µT²) of the field B = C·I + ambient that the cage makes for the set currents I, from the coil
  // matrix, the ambient and the supplies' currents (linearised: C·dI + dC·I + dA).
  [[nodiscard]] Eigen::Matrix3d field_covariance_uT2(const Eigen::Matrix3d& coil_matrix_uT_per_A,
                                                     const Eigen::Vector3d& currents_A) const;
};

// Reads an [uncertainty] table against the configured coil matrix. Refuses (hh::InputError, FILE:LINE and key)
// a malformed or negative figure, both or neither forms of the matrix's uncertainty, an empty source and
// unknown keys.
[[nodiscard]] CageUncertainty parse_cage_uncertainty(const TomlSection& section,
                                                     const Eigen::Matrix3d& coil_matrix_uT_per_A);

// The table as TOML text, "[uncertainty]" header included (per-element matrix form), `comment` lines after
// the header. parse_cage_uncertainty reads it back to the printed precision.
[[nodiscard]] std::string cage_uncertainty_toml(const CageUncertainty& uncertainty, const std::string& comment = {});

}  // namespace hh::cage
