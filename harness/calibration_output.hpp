// SPDX-License-Identifier: MIT
#pragma once
// How `harness calibrate` shows a result without --json: the readable summary laid out like the result table of
// Hu et al. 2019 (the JSON is calib_io/calibration_json.hpp's).
#include <string>

#include "calib/disturbance_fit.hpp"
#include "calib/temperature_vector_fit.hpp"
#include "calib/types.hpp"
#include "calib/vector_fit.hpp"

namespace hh::cli {

[[nodiscard]] std::string calibration_summary(const calib::CalibrationResult& r, const std::string& source);
[[nodiscard]] std::string vector_calibration_summary(const calib::VectorCalibration& v, const std::string& source);
[[nodiscard]] std::string temperature_calibration_summary(const calib::TemperatureCalibration& t,
                                                          const std::string& source);
[[nodiscard]] std::string disturbance_calibration_summary(const calib::DisturbanceFit& f, const std::string& source);

}  // namespace hh::cli
