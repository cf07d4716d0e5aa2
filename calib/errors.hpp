// SPDX-License-Identifier: MIT
#pragma once
#include <stdexcept>

namespace hh::calib {

// The data do not determine a calibration (planar, too few samples, not an ellipsoid, non-finite values,
// coverage below the minimum, ...). The message says why. The CLI maps it to exit code 3.
struct CalibrationRefused : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace hh::calib
