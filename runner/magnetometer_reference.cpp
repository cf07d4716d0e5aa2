// SPDX-License-Identifier: MIT
#include "runner/magnetometer_reference.hpp"

#include <fmt/format.h>

#include "calib_io/calibration_file.hpp"
#include "common/errors.hpp"

namespace hh::runner {

ReferenceCalibration load_reference_calibration(const std::filesystem::path& file, const std::string& sensor) {
  // The one calibration reader (calib_io/), as `harness apply` uses it: the file names this sensor's
  // calibration, or holds a campaign's results for it.
  const calib_io::LoadedCalibration c =
      calib_io::load_calibration(file.string(), sensor, "vector", calib_io::SingleCalibration::belongs_to_sensor);
  return {c.Kc, c.bc, c.source};
}

std::string MagnetometerReference::name() const {
  return fmt::format("{} calibrated by {}", sensor_.description(), calibration_.source);
}

Eigen::Vector3d MagnetometerReference::sample_uT() {
  for (int attempt = 0; attempt < 5; ++attempt) {
    const sensors::Sample s = sensor_.read();
    if (s.flags.good()) return calibration_.Kc * s.field_uT + calibration_.bc;
  }
  throw HardwareError(
      fmt::format("{}: five samples in a row were flagged (saturated, stale or frozen): not a "
                  "usable reference",
                  sensor_.description()));
}

}  // namespace hh::runner
