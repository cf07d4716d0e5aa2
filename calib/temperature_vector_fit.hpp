// SPDX-License-Identifier: MIT
#pragma once
// The vector calibration with offsets and scales linear in temperature, for samples taken with a reference
// vector and a temperature each: h = (Kc + ΔT·Kc_per_C)·raw + bc + ΔT·bc_per_C, ΔT = T − T0. Linear least
// squares of the reference B on [raw, 1, ΔT·raw, ΔT], 8 parameters per axis; the calibration direction is
// regressed because that is the form a flight computer applies (the errors-in-variables bias of raw noise
// σ on a field H is (σ/H)², 1e-6 at 0.05 µT on 50 µT).
#include <cstddef>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "calib/types.hpp"

namespace hh::calib {

struct TemperatureCalibration {
  Eigen::Matrix3d Kc, Kc_per_C;  // 1, 1/°C
  Eigen::Vector3d bc, bc_per_C;  // µT, µT/°C
  Eigen::Matrix3d sigma_Kc, sigma_Kc_per_C;
  Eigen::Vector3d sigma_bc, sigma_bc_per_C;
  double reference_temperature_C = 0;  // T0
  double temperature_spread_C = 0;     // standard deviation of T
  double vector_residual_rms_uT = 0;   // RMS of |h − B|
  std::size_t n_samples = 0;           // given
  std::size_t n_used = 0;              // fitted (all but the outliers)
  std::vector<std::size_t> outliers;   // 0-based indices the robust fit excluded (robust_vector_fit.hpp)
};

// The smallest temperature spread (standard deviation, °C) taken to determine the temperature terms.
inline constexpr double kMinTemperatureSpreadC = 0.1;

// raw, reference: 3 x N (µT); temperature_C: N. T0 defaults to the mean temperature. Throws
// CalibrationRefused when the reference fields do not span three dimensions, when the temperature spread is
// below kMinTemperatureSpreadC or does not vary independently of the field, or a value is not finite.
[[nodiscard]] TemperatureCalibration fit_vector_with_temperature(const Samples& raw, const Samples& reference,
                                                                 const Eigen::VectorXd& temperature_C,
                                                                 std::optional<double> reference_temperature_C);

}  // namespace hh::calib
